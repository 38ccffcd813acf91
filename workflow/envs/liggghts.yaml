# For --use-conda only (untested here: the tested set-up is Debian's liggghts 3.8.0, tools/setup.sh).
channels: [conda-forge]
dependencies:
  - python=3.11
  - liggghts
