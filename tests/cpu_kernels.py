"""The CTranslate2 CPU kernels that tests asserting on transcripts run Whisper under.

CTranslate2 picks its kernels by CPU, and tiny.en's text can change with them: a transcript
right under one kernel only is a knife edge that another machine falls off. So such tests
run once per kernel (`CT2_FORCE_CPU_ISA`): AVX2 and AVX512 where this CPU has them, and AVX
as well where it has only one of the two, so that every machine checks at least two.
"""

import os
from pathlib import Path
from typing import Dict, List

# what each kernel needs of the CPU (Linux /proc/cpuinfo flags), as CTranslate2 checks them
_KERNEL_FLAGS = {'AVX512': {'avx512f', 'avx512bw', 'avx512vl', 'avx512dq', 'avx512cd'},
                 'AVX2': {'avx2', 'fma'}, 'AVX': {'avx'}}


def _cpu_flags() -> set:
    for line in Path('/proc/cpuinfo').read_text().splitlines():
        if line.startswith('flags'):
            return set(line.split(':', 1)[1].split())
    return set()


def transcript_kernels() -> List[str]:
    flags = _cpu_flags()
    kernels = [k for k in ('AVX2', 'AVX512') if _KERNEL_FLAGS[k] <= flags]
    if len(kernels) < 2 and _KERNEL_FLAGS['AVX'] <= flags:
        kernels.append('AVX')
    return kernels


def kernel_env(kernel: str) -> Dict[str, str]:
    """This process's environment with Whisper forced onto `kernel`."""
    return dict(os.environ, CT2_FORCE_CPU_ISA=kernel)
