from setuptools import find_packages, setup

package_name = 'waypoint_manager'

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
        'Waypoint manager: straight legs with circle of acceptance and a cubic '
        'Hermite spline path, projection theta* (eqs. 1-7).'),
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'waypoint_manager_node = waypoint_manager.node:main',
        ],
    },
)
