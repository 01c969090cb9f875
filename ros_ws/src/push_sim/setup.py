from glob import glob

from setuptools import find_packages, setup

package_name = 'push_sim'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml', 'README.md']),
        ('share/' + package_name + '/objects', glob('objects/*.yaml')),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='push dev',
    maintainer_email='dev@push.local',
    description='PyBullet simulator and driver node for planar pushing with a UR10.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={
        'console_scripts': [
            'sim = push_sim.entry_points:sim',
            'bench = push_sim.bench:main',
            'datagen = push_sim.datagen:main',
        ],
    },
)
