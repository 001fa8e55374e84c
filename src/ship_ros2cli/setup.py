from setuptools import find_packages, setup

package_name = 'ship_ros2cli'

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
        'The daily ros2 verbs (topic, node, param, service, lifecycle, bag info) for the '
        'minimal ros2 front end tools/ros2; a tool for people, no vessel depends on it.'),
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
)
