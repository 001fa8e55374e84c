import glob
import os

from setuptools import find_packages, setup

package_name = 'mission_tools'
# The workspace's scenario files are installed with the tools that run them.
here = os.path.dirname(os.path.abspath(__file__))
scenarios = sorted(glob.glob(os.path.join(here, '..', '..', 'config', 'scenarios', '*.yaml')))
# ... and the Fast DDS profile that keeps LOCALHOST discovery on the loopback.
dds_profiles = sorted(glob.glob(os.path.join(here, '..', '..', 'config', 'dds', '*.xml')))

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/scenarios', [os.path.relpath(p, here) for p in scenarios]),
        ('share/' + package_name + '/dds', [os.path.relpath(p, here) for p in dds_profiles]),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='vf-path-following maintainers',
    maintainer_email='maintainers@vf-path-following.invalid',
    description=(
        'Mission tools: in-process batch runner, vectorised campaigns on Dask, launch-free '
        'bring-up, MCAP bag recorder, player and analysis.'),
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'run_mission = mission_tools.run_mission:main',
            'analyze_bag = mission_tools.analyze_bag:main',
            'play_bag = mission_tools.play_bag:main',
            'bag_recorder = mission_tools.recorder:main',
            'batch_run = mission_tools.batch:main',
            'compare_laws = mission_tools.compare:main',
            'convergence = mission_tools.convergence:main',
            'send_waypoints = mission_tools.send_waypoints:main',
            'campaign = mission_tools.campaign:main',
        ],
    },
)
