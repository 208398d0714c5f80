from setuptools import find_packages, setup

PACKAGE = "pushlearn_common"

setup(
    name=PACKAGE,
    version="0.1.0",
    packages=find_packages(exclude=["test"]),
    data_files=[
        ("share/ament_index/resource_index/packages", ["resource/" + PACKAGE]),
        ("share/" + PACKAGE, ["package.xml"]),
    ],
    package_data={PACKAGE: ["*.xml"]},
    install_requires=["setuptools"],
    zip_safe=False,
    description="What every pushlearn node shares: wire format, node plumbing, bounds.",
    license="Apache-2.0",
)
