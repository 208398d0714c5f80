from setuptools import find_packages, setup

PACKAGE = "pushlearn_bag"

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
    description="rosbag2-compatible MCAP recorder, player and offline bag reader.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "recorder = pushlearn_bag.recorder:main",
            "player = pushlearn_bag.player:main",
        ],
    },
)
