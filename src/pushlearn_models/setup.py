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
    description="Memory-based online push learners, their nodes, runners and evaluation.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "evaluate = pushlearn_models.evaluation.cli:main",
            "model_node = pushlearn_models.model_node:main",
            "push_task_runner = pushlearn_models.push_task_runner:main",
            "move_to_target_runner = pushlearn_models.move_to_target_runner:main",
        ],
    },
)
