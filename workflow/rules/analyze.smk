rule profiles:
    input:
        lambda wc: fields_of(wc.run),
    output:
        f"{OUT}/profiles/{{run}}.nc",
    log:
        f"{OUT}/logs/profiles/{{run}}.log",
    params:
        band=lambda wc: analysis_value(wc.run, "band_d", 10),
        threshold=lambda wc: analysis_value(wc.run, "threshold", 0.5),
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
        lambda wc: expand(f"{OUT}/spectra/{{point}}.nc", point=ALL_GROUPS[wc.group]),
    output:
        table=f"{OUT}/scaling/{{group}}.csv",
        figure=report(f"{OUT}/figures/master_{{group}}.png", category="master curves"),
    log:
        f"{OUT}/logs/scaling/{{group}}.log",
    params:
        window=lambda wc: group_k_window(wc.group),
        n_boot=AN.get("n_boot", 100),
        t_window=lambda wc: group_t_window(wc.group),
    conda:
        "../envs/granular-rt.yaml"
    threads: 1
    resources:
        mem_mb=res("scaling", "mem_mb", 2000),
        runtime=res("scaling", "runtime", 30),
    retries: 1
    shell:
        "grt scaling {input} --group {wildcards.group} --table {output.table} "
        "--figure {output.figure} --n-boot {params.n_boot} {params.window} {params.t_window} "
        "> {log} 2>&1"


# the exponents of a group over several fit windows (analysis.window_scan)
rule windows:
    input:
        lambda wc: expand(f"{OUT}/spectra/{{point}}.nc", point=ALL_GROUPS[wc.group]),
    output:
        csv=report(f"{OUT}/tables/windows_{{group}}.csv", category="exponents"),
        md=f"{OUT}/tables/windows_{{group}}.md",
        tex=f"{OUT}/tables/windows_{{group}}.tex",
    log:
        f"{OUT}/logs/windows/{{group}}.log",
    params:
        windows=lambda wc: scan_windows(wc.group),
        n_boot=AN.get("n_boot", 100),
    conda:
        "../envs/granular-rt.yaml"
    threads: 1
    resources:
        mem_mb=res("scaling", "mem_mb", 2000),
        runtime=res("scaling", "runtime", 30),
    retries: 1
    shell:
        "grt windows {input} --group {wildcards.group} --table {output.csv} "
        "--n-boot {params.n_boot} {params.windows} > {log} 2>&1"


rule exponents:
    input:
        expand(f"{OUT}/scaling/{{group}}.csv", group=GROUPS),
    output:
        csv=report(f"{OUT}/tables/exponents.csv", category="exponents"),
        md=f"{OUT}/tables/exponents.md",
        tex=f"{OUT}/tables/exponents.tex",
    log:
        f"{OUT}/logs/exponents.log",
    params:
        reference=(lambda wc: "--reference '{}:{}'".format(
            AN["reference"]["name"], ",".join(f"{k}={AN['reference'][k]}"
                                              for k in ("zeta", "z", "beta")
                                              if k in AN["reference"]))
            if AN.get("reference") else ""),
    conda:
        "../envs/granular-rt.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    retries: 1
    shell:
        "grt table {input} -o {output.csv} {params.reference} > {log} 2>&1"


# the studies: each variant's exponents beside the point's own, and the shifts
rule sensitivity:
    input:
        expand(f"{OUT}/scaling/{{group}}.csv", group=STUDY_GROUPS),
    output:
        csv=report(f"{OUT}/tables/sensitivity.csv", category="exponents"),
        md=f"{OUT}/tables/sensitivity.md",
        tex=f"{OUT}/tables/sensitivity.tex",
    log:
        f"{OUT}/logs/sensitivity.log",
    params:
        changes=lambda wc: " ".join(
            "--change 'study_{}={}'".format(
                v, ", ".join(f"{k} = {val}" for k, val in VARIANTS[v].items()))
            for v in VARIANTS if v != "base"),
    conda:
        "../envs/granular-rt.yaml"
    threads: 1
    resources:
        mem_mb=500,
        runtime=5,
    retries: 1
    shell:
        "grt table {input} -o {output.csv} --baseline study_base {params.changes} "
        "> {log} 2>&1"
