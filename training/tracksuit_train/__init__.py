"""Training, export and dataset tooling for tracksuit's two networks (Kim et al. 2023).

Entry points (run from ``training/`` or with ``PYTHONPATH=training``):

- ``python -m tracksuit_train.build  --config configs/X.toml``  build the dataset (calls ``tracksuit dataset``)
- ``python -m tracksuit_train.train  --config configs/X.toml``  train the body or hand model
- ``python -m tracksuit_train.export --config configs/X.toml``  write the ONNX file and fixtures
"""

__version__ = "0.1.0"
