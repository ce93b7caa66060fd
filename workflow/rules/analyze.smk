rule profiles:
    input:
        f"{OUT}/runs/{{run}}/fields.nc",
    output:
        f"{OUT}/profiles/{{run}}.nc",
    log:
        f"{OUT}/logs/profiles/{{run}}.log",
    params:
        band=AN.get("band_d", 10),
        threshold=AN.get("threshold", 0.5),
    conda:
        "../envs/granular-rt.yaml"
    threads: 1
    resources:
        mem_mb=res("profiles", "mem_mb", 1000),
        runtime=res("profiles", "runtime", 10),
    retries: 1
    shell:
        "grt profiles {input} -o {output} --band {params.band} "
        "--threshold {params.threshold} > {log} 2>&1"


rule spectra:
    input:
        lambda wc: expand(f"{OUT}/profiles/{{run}}.nc", run=point_runs(wc.point)),
    output:
        f"{OUT}/spectra/{{point}}.nc",
    log:
        f"{OUT}/logs/spectra/{{point}}.log",
    conda:
        "../envs/granular-rt.yaml"
    threads: 1
    resources:
        mem_mb=res("spectra", "mem_mb", 1000),
        runtime=res("spectra", "runtime", 10),
    retries: 1
    shell:
        "grt spectra {input} -o {output} > {log} 2>&1"


rule scaling:
    input:
        lambda wc: expand(f"{OUT}/spectra/{{point}}.nc", point=GROUPS[wc.group]),
    output:
        table=f"{OUT}/scaling/{{group}}.csv",
        figure=report(f"{OUT}/figures/master_{{group}}.png", category="master curves"),
    log:
        f"{OUT}/logs/scaling/{{group}}.log",
    params:
        window=("--k-window " + " ".join(str(v) for v in AN["k_window"])
                if AN.get("k_window") else ""),
        n_boot=AN.get("n_boot", 100),
    conda:
        "../envs/granular-rt.yaml"
    threads: 1
    resources:
        mem_mb=res("scaling", "mem_mb", 2000),
        runtime=res("scaling", "runtime", 30),
    retries: 1
    shell:
        "grt scaling {input} --group {wildcards.group} --table {output.table} "
        "--figure {output.figure} --n-boot {params.n_boot} {params.window} > {log} 2>&1"


rule exponents:
    input:
        expand(f"{OUT}/scaling/{{group}}.csv", group=GROUPS),
    output:
        csv=report(f"{OUT}/tables/exponents.csv", category="exponents"),
        md=f"{OUT}/tables/exponents.md",
        tex=f"{OUT}/tables/exponents.tex",
    log:
        f"{OUT}/logs/exponents.log",
    conda:
        "../envs/granular-rt.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    shell:
        "grt table {input} -o {output.csv} > {log} 2>&1"
