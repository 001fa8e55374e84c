from setuptools import find_packages, setup

package_name = 'ship_testing'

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
        'Test support only (not for a vessel): the in-process node-test harness on a claimed '
        'ROS_DOMAIN_ID.'),
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
        ],
    },
)
