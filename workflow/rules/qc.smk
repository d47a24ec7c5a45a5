# Quality control over the stages: the warnings of the data (boxes outside the image,
# gaps in the frame numbering) and of the navigation graphs (regions with another
# learner's frames), counted in one table (rliac.qc).


rule qc_warnings:
    """Count the warnings of the dataset and of the navigation graphs, per kind and
    file (each is also logged)."""
    input:
        manifest=MANIFEST,
        graphs=[layout.graph_path(config, g) for g in SIM["graphs"]],
    output:
        table=report(
            layout.qc_path(config, "warnings.tsv"),
            caption="../report/qc_warnings.rst",
            category="5. Quality control",
            labels={"table": "warnings (TSV)"},
        ),
        html=report(
            layout.qc_path(config, "warnings.html"),
            caption="../report/qc_warnings.rst",
            category="5. Quality control",
            labels={"table": "warnings"},
        ),
    log:
        layout.log_path(config, "qc_warnings"),
    conda:
        "../envs/rliac.yaml"
    threads: 1
    resources:
        mem_mb=1000,
        runtime=5,
    script:
        "../scripts/qc_warnings.py"
