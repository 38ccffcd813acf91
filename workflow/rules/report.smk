# The report: snakemake --report results/report.zip (every report() output above, captioned).
report: "../report/workflow.rst"
