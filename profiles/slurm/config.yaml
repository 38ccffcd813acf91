# snakemake --profile profiles/slurm   (Snakemake's SLURM executor plugin)
executor: slurm
jobs: 20
keep-going: true
rerun-incomplete: true
latency-wait: 30
default-resources:
  slurm_partition: debug
  runtime: 30
  mem_mb: 2000
  cpus_per_task: 1
