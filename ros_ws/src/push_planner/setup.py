from setuptools import find_packages, setup

package_name = 'push_planner'

# One line per executable: 'name = push_planner.module:main'.
console_scripts = [
    'train_fde = push_planner.training.train_fde:main',
    'train_ppe = push_planner.training.train_ppe:main',
    'train_ppe_spread = push_planner.training.train_ppe_spread:main',
    'train_cap = push_planner.training.train_cap:main',
    'train_encoder = push_planner.training.train_encoder:main',
    'model_metrics = push_planner.training.model_metrics:main',
    'bench_models = push_planner.bench.bench_models:main',
    'ppe = push_planner.entry_points:ppe',
    'planner = push_planner.entry_points:planner',
    'bench_planner = push_planner.bench.bench_planner:main',
    'evaluate = push_planner.evaluation.evaluate:main',
    'bench_eval = push_planner.bench.bench_eval:main',
    'bringup = push_planner.nodes.bringup:main',
    'demo = push_planner.demo.demo:main',
    'record = push_planner.recording.recorder:main',
    'replay = push_planner.recording.replay:main',
    'render_bag = push_planner.demo.render_bag:main',
    'view = push_planner.view.node:main',
]

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', ['config/planner.yaml', 'config/ppe.yaml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='push dev',
    maintainer_email='dev@push.local',
    description='CAP, FDE and PPE models, their training, the PPE and planner nodes.',
    license='Apache-2.0',
    tests_require=['pytest'],
    entry_points={'console_scripts': console_scripts},
)
