from glob import glob

from setuptools import find_packages, setup

package_name = 'face_detection'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/launch', glob('launch/*')),
        ('share/' + package_name + '/config', glob('config/*')),
        # provisioned or supplied models (git-ignored), installed when present at build time
        ('share/' + package_name + '/models', glob('models/*.onnx')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='CSSR4Africa perception team',
    maintainer_email='cssr4africa@example.org',
    description='Face and mutual gaze detection and localization (D4.2.2): faces, head pose, mutual gaze, faces tied to person tracks.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'face_detection = face_detection.face_detection_application:main'
        ],
    },
)
