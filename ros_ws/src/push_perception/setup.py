from glob import glob

from setuptools import find_packages, setup

package_name = 'push_perception'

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
    maintainer_email='dev@example.com',
    description='Mask geometry library and the perception node.',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'perception = push_perception.entry_points:perception',
            'perception_bench = push_perception.bench:main',
            'calibrate = push_perception.calibrate_node:main',
            'board_image = push_perception.board_image:main',
            'rgbd_mask = push_perception.entry_points:rgbd_mask',
        ],
    },
)
