"""What pyproject.toml cannot say: the top-level models/ folder ships as the package ``mjland._models``.

models/ stays at the repository's top level, where people look for it; the wheel and the sdist
carry its files inside the package (``mjland/_models/``), where ``mjland.paths`` finds them with
importlib.resources. A ``package-dir`` mapping needs the package named in ``packages``, and
pyproject.toml's ``packages.find`` can only name packages found in mjland/, so the list is made
here (every package under mjland/ plus the mapped one); the files it ships are pyproject.toml's
``[tool.setuptools.package-data]``.
"""

from setuptools import find_packages, setup

setup(
    packages=[*find_packages(include=["mjland", "mjland.*"]), "mjland._models"],
    package_dir={"mjland._models": "models"},
)
