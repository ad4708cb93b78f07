from setuptools import find_packages, setup

PACKAGE = "a1_bag"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
    ],
    install_requires=["setuptools", "pyyaml", "rosbags", "mcap"],
    extras_require={"test": ["pytest"]},
    zip_safe=True,
    description="Bag files as ros2 bag record -s mcap writes them, written and read without ROS.",
    license="Apache-2.0",
    entry_points={"console_scripts": []},
)
