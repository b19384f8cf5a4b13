import os
from glob import glob

from setuptools import find_packages, setup

package_name = 'speech_event'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/launch', glob('launch/*')),
        ('share/' + package_name + '/config', glob('config/*')),
        ('share/' + package_name + '/data', glob('data/*')),
        # provisioned or supplied models (git-ignored), installed when present at build time:
        # ONNX files, and CTranslate2 model directories (faster-whisper) file by file
        ('share/' + package_name + '/models', glob('models/*.onnx')),
        *[('share/' + package_name + '/' + os.path.normpath(directory), glob(directory + '*'))
          for directory in glob('models/*/')],
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='CSSR4Africa perception team',
    maintainer_email='cssr4africa@example.org',
    description='Speech event (D4.3.2): speech recognition (Silero VAD + faster-whisper), speech localization (SRP-PHAT) and an audio recorder.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'speech_recognition = speech_event.speech_event_application:main_speech_recognition',
            'speech_localization = speech_event.speech_event_application:main_speech_localization',
            'audio_recorder = speech_event.speech_event_application:main_audio_recorder',
            'speaker_matching = speech_event.speech_event_application:main_speaker_matching',
        ],
    },
)
