import glob
import os

from setuptools import find_packages, setup

package_name = 'ship_bringup'

# The workspace's config/ folders (scenarios, DDS profile, campaign specs) are installed under
# share/ship_bringup/<kind> (ship_common.resources finds them there).
here = os.path.dirname(os.path.abspath(__file__))
config = os.path.join(here, '..', '..', 'config')
config_files = [('share/' + package_name + '/' + kind,
                 sorted(os.path.relpath(p, here)
                        for p in glob.glob(os.path.join(config, kind, '*.' + ext))))
                for kind, ext in (('scenarios', 'yaml'), ('dds', 'xml'), ('campaigns', 'yaml'),
                                  ('ships', 'yaml'))]

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ] + config_files,
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='vf-path-following maintainers',
    maintainer_email='maintainers@vf-path-following.invalid',
    description=(
        'Launch-free bring-up: run_mission, child processes, the supervisor monitor, '
        'send_waypoints; installs the scenario files and the loopback DDS profile.'),
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'run_mission = ship_bringup.run_mission:main',
            'send_waypoints = ship_bringup.send_waypoints:main',
            'live_view = ship_bringup.live_view:main',
        ],
    },
)
