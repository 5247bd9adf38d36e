"""ament_python set-up of closed_chain_sim: `ros2 run closed_chain_sim <executable>` finds the
console scripts in lib/closed_chain_sim (setup.cfg), the package via the ament index marker, and
the runner, demo and launch files find the robots through the `closed_chain_sim.robots` entry
points (closed_chain_sim.runtime.graph.registry)."""

from glob import glob

from setuptools import find_packages, setup

PACKAGE = 'closed_chain_sim'

setup(
    name=PACKAGE,
    version='0.1.0',
    packages=find_packages(include=['closed_chain_sim*', 'diamond_ros*', 'octopod_ros*']),
    package_data={'closed_chain_sim.runtime.nodes': ['fastdds_profiles.xml']},  # read by Fast DDS (nodes/env.py)
    data_files=[
        ('share/ament_index/resource_index/packages', [f'resource/{PACKAGE}']),
        (f'share/{PACKAGE}', ['package.xml']),
        (f'share/{PACKAGE}/config', glob('config/*.yaml')),
        (f'share/{PACKAGE}/launch', glob('launch/*.py')),
        (f'share/{PACKAGE}/urdf', glob('urdf/*.urdf')),
        (f'share/{PACKAGE}/foxglove', glob('foxglove/*.json')),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='closed_chain_sim maintainers',
    maintainer_email='maintainers@closed-chain-sim.example.org',
    description='Closed-chain robot simulation node suite (octopod walker, diamond robot).',
    license='Apache-2.0',
    entry_points={
        'console_scripts': [
            'sim_clock = closed_chain_sim.runtime.clock.clock_node:main',
            'bag_recorder = closed_chain_sim.runtime.bags.recorder_node:main',
            'bag_player = closed_chain_sim.runtime.bags.player_node:main',
            'bag_recover = closed_chain_sim.runtime.bags.bag_recover:main',
            'run_graph = closed_chain_sim.runtime.runner:main',
            'diamond_trajectory = diamond_ros.nodes.trajectory_node:main',
            'diamond_ik = diamond_ros.nodes.ik_node:main',
            'diamond_dynamics = diamond_ros.nodes.dynamics_node:main',
            'diamond_plant = diamond_ros.nodes.plant_node:main',
            'diamond_visuals = diamond_ros.visuals.node:main',
            'octopod_trajectory = octopod_ros.nodes.trajectory_node:main',
            'octopod_gait = octopod_ros.nodes.gait_node:main',
            'octopod_cmdvel_trajectory = octopod_ros.nodes.cmdvel_node:main',
            'octopod_ik = octopod_ros.nodes.ik_node:main',
            'octopod_dynamics = octopod_ros.nodes.dynamics_node:main',
            'octopod_controller = octopod_ros.nodes.controller_node:main',
            'octopod_plant = octopod_ros.nodes.plant_node:main',
            'octopod_visuals = octopod_ros.visuals.node:main',
        ],
        # The robots of run_graph, the demo and the launch files (a Robot per entry point).
        'closed_chain_sim.robots': [
            'diamond = diamond_ros.robot:ROBOT',
            'octopod = octopod_ros.robot:ROBOT',
        ],
    },
)
