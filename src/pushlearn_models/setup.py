from setuptools import find_packages, setup

PACKAGE = "pushlearn_models"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
    ],
    package_data={PACKAGE: ["**/*.yaml"]},
    install_requires=["setuptools"],
    zip_safe=False,
    description="Memory-based online learners (AITM, AIM, gating and interaction-state models), their ROS 2 nodes, experiment runners and offline evaluation.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
        ],
    },
)
