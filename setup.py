"""The package list, which ``pyproject.toml`` cannot compute: ``microbot_rl`` with its
subpackages, and the Hydra configs of the top-level ``conf/`` shipped inside it as
``microbot_rl/conf`` (each config group a package whose YAML files are its data), so an installed
command finds its configs (:data:`microbot_rl.locations.CONFIG_DIR`) from any directory; and the
example vessel networks under ``microbot_rl/data``."""

from setuptools import find_namespace_packages, find_packages, setup

configs = ["microbot_rl." + name for name in find_namespace_packages(include=["conf", "conf.*"])]
setup(
    packages=find_packages(include=["microbot_rl", "microbot_rl.*"]) + configs,
    package_dir={"microbot_rl.conf": "conf"},
    package_data={"microbot_rl": ["data/networks/*.json"], **{name: ["*.yaml"] for name in configs}},
)
