from setuptools import find_packages, setup

package_name = 'ship_lab'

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
        'The laboratory: analyze_bag, compare_laws, convergence, campaigns on Dask, plots, '
        'benchmarks, and in-process runs written as bags.'),
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'analyze_bag = ship_lab.analyze_bag:main',
            'compare_laws = ship_lab.compare_laws:main',
            'convergence = ship_lab.convergence:main',
            'campaign = ship_lab.campaign:main',
            'validate_plant = ship_lab.validate_plant:main',
            'plant_residuals = ship_lab.plant_residuals:main',
            'feasibility_sweep = ship_lab.feasibility_sweep:main',
            'manoeuvring_report = ship_lab.manoeuvring_report:main',
            'run_figures = ship_lab.run_figures:main',
        ],
    },
)
