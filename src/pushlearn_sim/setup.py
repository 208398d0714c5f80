from setuptools import find_packages, setup

PACKAGE = "pushlearn_sim"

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
    description="PyBullet simulator of the pushlearn world (physics core and ROS 2 node).",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "sim_node = pushlearn_sim.sim_node:main",
        ],
    },
)
