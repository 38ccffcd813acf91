"""Write a rule's params.text to its output (snakemake script): a scene the DAG already built."""
import sys
sys.stderr = open(snakemake.log[0], "w")
from pathlib import Path

Path(snakemake.output[0]).write_text(snakemake.params.text)
