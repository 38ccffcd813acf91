# For --use-conda only (untested here: the tested set-up is Debian's yade 2023.02a, tools/setup.sh).
channels: [conda-forge]
dependencies:
  - yade
