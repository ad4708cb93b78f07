from setuptools import find_packages, setup

PACKAGE = "a1_policy"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
    ],
    install_requires=["setuptools", "numpy", "torch", "pyyaml"],
    extras_require={"test": ["pytest"]},
    zip_safe=True,
    description="The A1 stack's deployment nodes: estimator, policy, live saliency.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "estimator_node = a1_policy.estimator_node:main",
            "policy_node = a1_policy.policy_node:main",
            "control_node = a1_policy.control_node:main",
            "saliency_node = a1_policy.saliency_node:main",
        ]
    },
)
