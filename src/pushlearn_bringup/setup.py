from glob import glob

from setuptools import setup

PACKAGE = "pushlearn_bringup"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=[],
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
        ("share/" + PACKAGE + "/launch", sorted(glob("launch/*.launch.xml"))),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    description="ROS 2 XML launch files of pushlearn's graphs (demo, push task, move to target).",
    license="Apache-2.0",
)
