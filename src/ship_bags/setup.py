from setuptools import find_packages, setup

package_name = 'ship_bags'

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
        'Mission bags in the rosbag2 MCAP layout: writer, reader, message schemas, CDR '
        'helpers, step placement, the bag recorder node, play_bag and the bag-to-series '
        'conversion.'),
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'bag_recorder = ship_bags.bag_recorder:main',
            'play_bag = ship_bags.play_bag:main',
        ],
    },
)
