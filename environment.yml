# A conda environment equivalent to `pip install -e ".[viz,notebooks,test]"`.
# conda env create -f environment.yml && conda activate mhvlib
# tests/test_packaging.py keeps this list and pyproject.toml's dependencies in agreement.
name: mhvlib
channels:
  - conda-forge
dependencies:
  - python>=3.10
  - numpy>=1.24
  - scipy>=1.11
  - trimesh>=4.0
  - numba>=0.68
  - pyvista>=0.43
  - matplotlib>=3.7
  - imageio>=2.30
  - imageio-ffmpeg>=0.5
  - ipywidgets>=8.0
  - jupyterlab>=4.0
  - pytest>=7.4
  - nbval>=0.11
  - hypothesis>=6.80
  - ruff>=0.5
  - pyyaml>=6.0
  - ipykernel>=6.0
  - playwright>=1.40  # the browser test; it drives the system chromium (apt-get install chromium)
  - pip
  - pip:
      - libigl>=2.6
      - -e .
