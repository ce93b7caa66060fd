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


rule fingers:
    input:
        lambda wc: expand(f"{OUT}/spectra/{{point}}.nc", point=GROUPS[wc.group]),
    output:
        data=f"{OUT}/fingers/{{group}}.nc",
        figure=report(f"{OUT}/figures/size_invariance_{{group}}.png",
                      category="size invariance"),
    log:
        f"{OUT}/logs/fingers/{{group}}.log",
    conda:
        "../envs/granular-rt.yaml"
    threads: 1
    resources:
        mem_mb=res("fingers", "mem_mb", 1000),
        runtime=res("fingers", "runtime", 10),
    retries: 1
    shell:
        "grt fingers {input} -o {output.data} --figure {output.figure} "
        "--group {wildcards.group} > {log} 2>&1"
