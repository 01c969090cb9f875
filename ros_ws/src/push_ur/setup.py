from glob import glob

from setuptools import find_packages, setup

package_name = 'push_ur'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='push project',
    maintainer_email='dev@push.local',
    description='UR kinematics, the joint trajectory of one push, and the UR driver node.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'driver = push_ur.driver_node:main',
            'bench = push_ur.bench:main',
            'tip_position = push_ur.tip_position:main',
        ],
    },
)
