# One run per sweep row. A run directory that already holds a run (an interrupted job) is
# resumed from its checkpoint instead of started again; fields.nc appears only when complete.
rule simulate:
    input:
        config["base_config"],
    output:
        f"{OUT}/runs/{{run}}/fields.nc",
    log:
        f"{OUT}/logs/simulate/{{run}}.log",
    params:
        sets=sets,
        dir=lambda wc: f"{OUT}/runs/{wc.run}",
    conda:
        "../envs/granular-rt.yaml"
    threads: res("simulate", "threads", 1)
    resources:
        mem_mb=res("simulate", "mem_mb", 2000),
        runtime=res("simulate", "runtime", 60),
    retries: 1
    shell:
        "if [ -f {params.dir}/config.yaml ]; then grt resume {params.dir} -q; "
        "else grt simulate {input} {params.sets} --set numerics.threads={threads} "
        "-o {params.dir} -q; fi > {log} 2>&1"
