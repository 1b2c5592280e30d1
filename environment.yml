# Conda environment with the tested set: the same pins as requirements-ci.txt (a test keeps
# them in step). pip picks the torch build for your platform. `make browser-test` also needs
# a Chromium at /usr/bin/chromium (or CHROMIUM=/path/to/chrome).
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
      # the book: build, chapters paired with their notebooks, notebooks under test, widgets
      - jupyter-book==1.0.4.post1
      - sphinx-exercise==1.2.1
      - sphinx-mathjax-offline==0.0.2
      - jupytext==1.19.7
      - nbval==0.11.0
      - ipywidgets==8.1.9
      - ipykernel==7.4.0
      - nbclient==0.11.0
      - nbformat==5.11.1
      - ipython==9.19.1
      - playwright==1.66.0
      # mingle.export_policy's ONNX file
      - onnx==1.23.2
      - onnxscript==0.7.2
      - onnxruntime==1.32.0
      # offline W&B runs and sweeps through submitit
      - wandb==0.31.0
      - hydra-submitit-launcher==1.2.0
      - submitit==1.5.4
      - -e .
