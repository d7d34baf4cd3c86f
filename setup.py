"""Install mpc_walking as an ament_python package."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'mpc_walking'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', [f'resource/{PACKAGE}']),
        (f'share/{PACKAGE}', ['package.xml']),
        (f'share/{PACKAGE}/config', glob('config/*.yaml')),
        (f'share/{PACKAGE}/config/robots', glob('config/robots/*.yaml')),
        (f'share/{PACKAGE}/launch', glob('launch/*.launch.py')),
        (f'share/{PACKAGE}/urdf', glob('urdf/*.urdf') + ['urdf/NOTICE']),
        # The recorded scenarios, for bag_replay on an installed package.
        *((f'share/{PACKAGE}/bags/{name}', glob(f'bags/{name}/*'))
          for name in ('omnidirectional', 'bad_input')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='mpc_walking maintainers',
    maintainer_email='maintainers@mpc-walking.invalid',
    description='Omnidirectional humanoid walking with model predictive control.',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'walk_planner = mpc_walking.ros.walk_planner_node:main',
            'leg_ik = mpc_walking.ros.leg_ik_node:main',
            'bag_record = mpc_walking.bag.cli:record_main',
            'bag_replay = mpc_walking.bag.cli:replay_main',
            'mujoco_sim = mpc_walking.sim.mujoco_sim_node:main',
            'robot_description_publisher = mpc_walking.ros.robot_description_publisher_node:main',
        ],
    },
)
