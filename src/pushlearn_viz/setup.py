from setuptools import find_packages, setup

PACKAGE = "pushlearn_viz"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    description="Live view of the pushlearn graph in a browser: a Foxglove WebSocket bridge.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "foxglove_bridge = pushlearn_viz.foxglove_bridge:main",
        ],
    },
)
