from setuptools import find_packages, setup

package_name = 'ship_navsat'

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
        "The vessel's GNSS into the suite: NavSatFix, compass heading and fix velocity to "
        'odometry in map at a datum (navsat_adapter).'),
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'navsat_adapter_node = ship_navsat.node:main',
        ],
    },
)
