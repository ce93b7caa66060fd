rule snapshots:
    input:
        f"{OUT}/runs/{{run}}/fields.nc",
    output:
        report(f"{OUT}/figures/snapshots/{{run}}.png", category="snapshots"),
    log:
        f"{OUT}/logs/snapshots/{{run}}.log",
    conda:
        "../envs/granular-rt.yaml"
    threads: 1
    resources:
        mem_mb=res("snapshots", "mem_mb", 1000),
        runtime=res("snapshots", "runtime", 10),
    retries: 1
    shell:
        "grt plot snapshots {input} -o {output} > {log} 2>&1"
