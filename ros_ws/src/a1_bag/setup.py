from glob import glob

from setuptools import find_packages, setup

PACKAGE = "a1_bag"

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
    install_requires=["setuptools", "numpy", "rosbags", "mcap"],
    extras_require={"test": ["pytest"]},
    zip_safe=True,
    description="MCAP bags as ros2 bag record -s mcap writes them: writer, reader, and the recorder and player nodes.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "recorder_node = a1_bag.recorder_node:main",
            "player_node = a1_bag.player_node:main",
            "a1-record = a1_bag.recorder_node:main",
            "a1-play = a1_bag.player_node:main",
        ]
    },
)
