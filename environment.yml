# Conda environment with the tested set. pip picks the torch build for your platform.
name: mingle
channels:
  - conda-forge
dependencies:
  - python=3.11
  - pip
  - pip:
      - torch==2.13.0
      - torchrl==0.14.1
      - tensordict==0.14.3
      - vmas==1.5.2
      - numpy==2.4.6
      - matplotlib==3.11.2
      - pillow==13.0.0
      - pyyaml==6.0.4
      - tqdm==4.70.1
      - hydra-core==1.3.8
      - omegaconf==2.3.1
      - tensorboard==2.22.0
      - pytest==9.0.3
      - ruff==0.17.7
      - onnx==1.23.2
      - onnxscript==0.7.2
      - onnxruntime==1.32.0
      - -e .
