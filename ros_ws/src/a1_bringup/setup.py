from glob import glob

from setuptools import find_packages, setup

PACKAGE = "a1_bringup"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/config", glob("config/*.yaml")),
        (f"share/{PACKAGE}/launch", glob("launch/*.py")),
    ],
    install_requires=["setuptools", "pyyaml", "rich"],
    extras_require={"test": ["pytest"]},
    zip_safe=True,
    description="Starting the A1 stack: the a1-stack launcher, the launch file and the parameter files.",
    license="Apache-2.0",
    entry_points={"console_scripts": ["a1-stack = a1_bringup.stack:main"]},
)
