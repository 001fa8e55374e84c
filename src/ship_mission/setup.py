from setuptools import find_packages, setup

package_name = 'ship_mission'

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
    maintainer='vf-path-following maintainers',
    maintainer_email='maintainers@vf-path-following.invalid',
    description=(
        'The mission without ROS (pure, no rclpy): scenario assembly and checks, the one '
        'control step, the in-process runner (batch_run), the numpy fleet, the time series '
        'and the metrics.'),
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'batch_run = ship_mission.closed_loop:main',
        ],
    },
)
