# For --use-conda only: the environment the Python rules need.  The tested set-up is
# tools/setup.sh (a venv with requirements.txt); this spec mirrors it and was not run here.
channels: [conda-forge]
dependencies:
  - python=3.11
  - pip
  - pip:
      - -r ../../requirements.txt
      - -e ../..
