from setuptools import find_packages, setup

package_name = 'dec_bags'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='CSSR4Africa perception team',
    maintainer_email='cssr4africa@example.org',
    description='Bag tooling: scene generation, playback, recording, replay, scoring, soak.',
    license='Apache-2.0',
)
