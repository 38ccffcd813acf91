# snakemake --profile profiles/local
cores: 2
keep-going: true
printshellcmds: true
rerun-incomplete: true
