rule snapshots:
    input:
        f"{OUT}/runs/{{run}}/fields.nc",
    output:
        report(
            f"{OUT}/figures/snapshots/{{run}}.png",
            category="snapshots",
            caption="../report/snapshots.rst",
        ),
    log:
        f"{OUT}/logs/snapshots/{{run}}.log",
    conda:
        "../envs/granular-rt.yaml"
    shell:
        "grt plot snapshots {input:q} -o {output:q} > {log:q} 2>&1"


rule fingers:
    input:
        lambda wc: expand(f"{OUT}/spectra/{{point}}.nc", point=SWEEP.groups[wc.group]),
    output:
        data=f"{OUT}/fingers/{{group}}.nc",
        figure=report(
            f"{OUT}/figures/size_invariance_{{group}}.png",
            category="size invariance",
            caption="../report/invariance.rst",
        ),
    log:
        f"{OUT}/logs/fingers/{{group}}.log",
    conda:
        "../envs/granular-rt.yaml"
    shell:
        "grt fingers {input:q} -o {output.data:q} --figure {output.figure:q} "
        "--group {wildcards.group:q} > {log:q} 2>&1"


# the runs of a size group side by side at the same times (seed 0 of each grain size)
rule size_snapshots:
    input:
        lambda wc: [
            f"{OUT}/runs/{point}_seed~0/fields.nc" for point in SWEEP.groups[wc.group]
        ],
    output:
        report(
            f"{OUT}/figures/sizes_{{group}}.png",
            category="size invariance",
            caption="../report/invariance.rst",
        ),
    log:
        f"{OUT}/logs/size_snapshots/{{group}}.log",
    conda:
        "../envs/granular-rt.yaml"
    params:
        times=["--times", *AN["size_times"]] if AN.get("size_times") else [],
    shell:
        "grt plot sizes {input:q} -o {output:q} {params.times:q} > {log:q} 2>&1"


rule stages:
    input:
        lambda wc: SWEEP.fields_of(SWEEP.stages[wc.name]["run"]),
    output:
        report(
            f"{OUT}/figures/stages/{{name}}.png",
            category="snapshots",
            caption="../report/snapshots.rst",
        ),
    log:
        f"{OUT}/logs/stages/{{name}}.log",
    conda:
        "../envs/granular-rt.yaml"
    params:
        times=lambda wc: SWEEP.stages[wc.name]["times"],
    shell:
        "grt plot snapshots {input:q} --times {params.times:q} -o {output:q} > {log:q} 2>&1"
