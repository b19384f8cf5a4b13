from glob import glob

from setuptools import find_packages, setup

package_name = 'hri_bridge'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/launch', glob('launch/*')),
        ('share/' + package_name + '/config', glob('config/*')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='CSSR4Africa perception team',
    maintainer_email='cssr4africa@example.org',
    description='Optional ROS4HRI (REP-155) output: the stack\'s faces, person tracks and persons under /humans.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'ros4hri_bridge = hri_bridge.hri_bridge_application:main'
        ],
    },
)
