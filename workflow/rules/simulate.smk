# One run per sweep row. A run directory that already holds a run (an interrupted job, or
# one its time limit stopped: the rule is retried up to resources.simulate.resubmits times)
# is resumed from its checkpoint instead of started again; fields.nc appears only when
# complete.
rule simulate:
    input:
        config["base_config"],
    output:
        f"{OUT}/runs/{{run}}/fields.nc",
    log:
        f"{OUT}/logs/simulate/{{run}}.log",
    retries: SWEEP.resource("simulate", "resubmits")
    conda:
        "../envs/granular-rt.yaml"
    threads: SWEEP.resource("simulate", "threads")
    resources:
        mem_mb=SWEEP.resource("simulate", "mem_mb"),
        runtime=SWEEP.resource("simulate", "runtime"),
    params:
        sets=lambda wc: SWEEP.set_options(wc.run),
        dir=lambda wc: f"{OUT}/runs/{wc.run}",
        config=lambda wc: f"{OUT}/runs/{wc.run}/config.yaml",
    shell:
        "if [ -f {params.config:q} ]; then grt resume {params.dir:q} -q; "
        "else grt simulate {input:q} {params.sets:q} --set numerics.threads={threads} "
        "-o {params.dir:q} -q; fi > {log:q} 2>&1"
