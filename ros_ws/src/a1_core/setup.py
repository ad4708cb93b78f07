from glob import glob

from setuptools import find_packages, setup

PACKAGE = "a1_core"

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
    install_requires=["setuptools", "numpy", "torch", "safetensors", "rosbags"],
    extras_require={"test": ["pytest"]},
    zip_safe=True,
    description="The A1 conventions and the no-ROS, no-PyBullet cores (states, estimator, tasks, network, checkpoint).",
    license="Apache-2.0",
    entry_points={"console_scripts": []},
)
