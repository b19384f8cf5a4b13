"""Test signals for Pepper's microphones (far-field plane waves, naoqi AudioBuffer payloads)
and sending them to a node."""

import time
from pathlib import Path

import numpy as np

from speech_event.core.microphone_array import load_microphone_array

WORKSPACE = Path(__file__).resolve().parents[1]
PEPPER = load_microphone_array(WORKSPACE / 'speech_event' / 'data' / 'pepper_microphones.yaml')
FS = 48000
CHUNK = 4096
CHANNEL_MAP = [3, 5, 0, 2]   # naoqi_driver's interleaving order


def plane_wave(azimuth_deg: float, n: int, seed: int = 0, level: float = 0.1,
               positions: np.ndarray = PEPPER.positions, c: float = 343.0) -> np.ndarray:
    """White noise arriving from `azimuth_deg` (far field), [microphones, n] float32, each
    microphone's copy advanced by exactly its lead (a phase shift: fractional delays)."""
    source = np.random.default_rng(seed).standard_normal(n)
    azimuth = np.radians(azimuth_deg)
    lead_s = positions @ np.array([np.cos(azimuth), np.sin(azimuth), 0.0]) / c
    omega = 2 * np.pi * np.fft.rfftfreq(n, 1 / FS)
    spectra = np.fft.rfft(source)[None, :] * np.exp(1j * omega[None, :] * lead_s[:, None])
    return (level * np.fft.irfft(spectra, n)).astype(np.float32)


def incoherent_noise(n: int, seed: int = 0, level: float = 0.1) -> np.ndarray:
    """Independent noise at every microphone: nothing to localise."""
    rng = np.random.default_rng(seed)
    return (level * rng.standard_normal((len(PEPPER.names), n))).astype(np.float32)


def interleave(signals: np.ndarray, channel_map=CHANNEL_MAP) -> np.ndarray:
    """int16 AudioBuffer data of `signals` (rows in PEPPER order), frame-major."""
    rows = [PEPPER.channels.index(channel) for channel in channel_map]
    pcm = np.clip(np.rint(signals[rows] * 32768.0), -32768, 32767).astype(np.int16)
    return pcm.T.reshape(-1)


def send_until(send, answered, tries: int = 5, seconds: float = 3.0) -> bool:
    """Call `send()` until `answered()` comes true within `seconds` of a call, `tries` times
    at most. A best-effort subscriber may match a publisher a moment after the publisher
    matched it, and miss what was sent first."""
    for _ in range(tries):
        send()
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            if answered():
                return True
            time.sleep(0.02)
    return False
