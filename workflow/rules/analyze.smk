# the solid fraction near the front at every record, compact (what any re-analysis needs)
rule reduce:
    input:
        f"{OUT}/runs/{{run}}/fields.nc",
    output:
        f"{OUT}/reduced/{{run}}.nc",
    log:
        f"{OUT}/logs/reduce/{{run}}.log",
    conda:
        "../envs/granular-rt.yaml"
    params:
        # the window reaches past the widest band analysed
        below=SWEEP.reduce_below(),
    shell:
        "grt reduce {input:q} -o {output:q} --below {params.below:q} > {log:q} 2>&1"


rule profiles:
    input:
        lambda wc: SWEEP.reduced_of(wc.run),
    output:
        f"{OUT}/profiles/{{run}}.nc",
    log:
        f"{OUT}/logs/profiles/{{run}}.log",
    conda:
        "../envs/granular-rt.yaml"
    params:
        options=lambda wc: SWEEP.profile_options(wc.run),
    shell:
        "grt profiles {input:q} -o {output:q} {params.options:q} > {log:q} 2>&1"


# the other analyses of analysis.dependence (another band, another analysis cell)
rule profiles_alt:
    input:
        lambda wc: SWEEP.reduced_of(wc.run),
    output:
        f"{OUT}/profiles/{{alt}}/{{run}}.nc",
    log:
        f"{OUT}/logs/profiles/{{alt}}/{{run}}.log",
    conda:
        "../envs/granular-rt.yaml"
    params:
        options=lambda wc: SWEEP.profile_options(wc.run, wc.alt),
    shell:
        "grt profiles {input:q} -o {output:q} {params.options:q} > {log:q} 2>&1"


rule spectra:
    input:
        lambda wc: expand(f"{OUT}/profiles/{{run}}.nc", run=SWEEP.point_runs(wc.point)),
    output:
        f"{OUT}/spectra/{{point}}.nc",
    log:
        f"{OUT}/logs/spectra/{{point}}.log",
    conda:
        "../envs/granular-rt.yaml"
    shell:
        "grt spectra {input:q} -o {output:q} > {log:q} 2>&1"


rule spectra_alt:
    input:
        lambda wc: expand(
            f"{OUT}/profiles/{wc.alt}/{{run}}.nc", run=SWEEP.point_runs(wc.point)
        ),
    output:
        f"{OUT}/spectra/{{alt}}/{{point}}.nc",
    log:
        f"{OUT}/logs/spectra/{{alt}}/{{point}}.log",
    conda:
        "../envs/granular-rt.yaml"
    shell:
        "grt spectra {input:q} -o {output:q} > {log:q} 2>&1"


rule scaling:
    input:
        nominal=lambda wc: expand(
            f"{OUT}/spectra/{{point}}.nc", point=SWEEP.all_groups[wc.group]
        ),
        alternatives=lambda wc: [
            f"{OUT}/spectra/{alt}/{p}.nc"
            for alt in SWEEP.group_dependences(wc.group)
            for p in SWEEP.all_groups[wc.group]
        ],
    output:
        table=f"{OUT}/scaling/{{group}}.csv",
        dependence=f"{OUT}/scaling/dependence/{{group}}.csv",
        figure=report(
            f"{OUT}/figures/master_{{group}}.png",
            category="master curves",
            caption="../report/master.rst",
        ),
    log:
        f"{OUT}/logs/scaling/{{group}}.log",
    conda:
        "../envs/granular-rt.yaml"
    resources:
        mem_mb=SWEEP.resource("scaling", "mem_mb"),
        runtime=SWEEP.resource("scaling", "runtime"),
    params:
        window=lambda wc: SWEEP.k_window_options(wc.group),
        n_boot=SWEEP.n_boot,
        t_window=lambda wc: SWEEP.t_window_options(wc.group),
        dependence=lambda wc: SWEEP.dependence_options(wc.group),
        test=SWEEP.test_options(),
    shell:
        "grt scaling {input.nominal:q} --group {wildcards.group:q} --table {output.table:q} "
        "--dependence-table {output.dependence:q} --figure {output.figure:q} "
        "--n-boot {params.n_boot:q} {params.window:q} {params.t_window:q} "
        "{params.dependence:q} {params.test:q} > {log:q} 2>&1"


# the exponents of a group over several fit windows (analysis.window_scan)
rule windows:
    input:
        lambda wc: expand(
            f"{OUT}/spectra/{{point}}.nc", point=SWEEP.all_groups[wc.group]
        ),
    output:
        csv=report(
            f"{OUT}/tables/windows_{{group}}.csv",
            category="exponents",
            caption="../report/windows.rst",
        ),
        md=f"{OUT}/tables/windows_{{group}}.md",
        tex=f"{OUT}/tables/windows_{{group}}.tex",
        settling=f"{OUT}/tables/windows_{{group}}_settling.md",
    log:
        f"{OUT}/logs/windows/{{group}}.log",
    conda:
        "../envs/granular-rt.yaml"
    resources:
        mem_mb=SWEEP.resource("scaling", "mem_mb"),
        runtime=SWEEP.resource("scaling", "runtime"),
    params:
        windows=lambda wc: SWEEP.scan_options(wc.group),
        n_boot=SWEEP.n_boot,
    shell:
        "grt windows {input:q} --group {wildcards.group:q} --table {output.csv:q} "
        "--n-boot {params.n_boot:q} {params.windows:q} > {log:q} 2>&1"


# each seed of a group fitted alone, and the scatter (analysis.seed_scatter)
rule seeds:
    input:
        lambda wc: expand(
            f"{OUT}/spectra/{{point}}.nc", point=SWEEP.all_groups[wc.group]
        ),
    output:
        csv=report(
            f"{OUT}/tables/seeds_{{group}}.csv",
            category="exponents",
            caption="../report/seeds.rst",
        ),
        md=f"{OUT}/tables/seeds_{{group}}.md",
        tex=f"{OUT}/tables/seeds_{{group}}.tex",
    log:
        f"{OUT}/logs/seeds/{{group}}.log",
    conda:
        "../envs/granular-rt.yaml"
    resources:
        mem_mb=SWEEP.resource("scaling", "mem_mb"),
        runtime=SWEEP.resource("scaling", "runtime"),
    params:
        window=lambda wc: SWEEP.k_window_options(wc.group),
        t_window=lambda wc: SWEEP.t_window_options(wc.group),
    shell:
        "grt seeds {input:q} --group {wildcards.group:q} --table {output.csv:q} "
        "{params.window:q} {params.t_window:q} > {log:q} 2>&1"


rule exponents:
    input:
        expand(f"{OUT}/scaling/{{group}}.csv", group=SWEEP.exponent_groups),
    output:
        csv=report(
            f"{OUT}/tables/exponents.csv",
            category="exponents",
            caption="../report/exponents.rst",
        ),
        md=f"{OUT}/tables/exponents.md",
        tex=f"{OUT}/tables/exponents.tex",
    log:
        f"{OUT}/logs/exponents.log",
    conda:
        "../envs/granular-rt.yaml"
    params:
        reference=SWEEP.reference_options(),
    shell:
        "grt table {input:q} -o {output.csv:q} {params.reference:q} > {log:q} 2>&1"


# each group's exponents at each band and cell of analysis.dependence, the nominal first
rule dependence:
    input:
        expand(f"{OUT}/scaling/dependence/{{group}}.csv", group=SWEEP.all_groups),
    output:
        csv=report(
            f"{OUT}/tables/dependence.csv",
            category="exponents",
            caption="../report/dependence.rst",
        ),
        md=f"{OUT}/tables/dependence.md",
    log:
        f"{OUT}/logs/dependence.log",
    conda:
        "../envs/granular-rt.yaml"
    shell:
        "grt table {input:q} -o {output.csv:q} --dependence > {log:q} 2>&1"


# the studies: each variant's exponents beside the point's own, and the shifts
rule sensitivity:
    input:
        expand(f"{OUT}/scaling/{{group}}.csv", group=SWEEP.study_groups),
    output:
        csv=report(
            f"{OUT}/tables/sensitivity.csv",
            category="exponents",
            caption="../report/sensitivity.rst",
        ),
        md=f"{OUT}/tables/sensitivity.md",
        tex=f"{OUT}/tables/sensitivity.tex",
    log:
        f"{OUT}/logs/sensitivity.log",
    conda:
        "../envs/granular-rt.yaml"
    params:
        changes=SWEEP.change_options(),
    shell:
        "grt table {input:q} -o {output.csv:q} --baseline study_base {params.changes:q} "
        "> {log:q} 2>&1"


# how long each run's detachment front lasts (the pack stays up)
rule fronts:
    input:
        expand(f"{OUT}/profiles/{{run}}.nc", run=SWEEP.simulated),
    output:
        csv=report(
            f"{OUT}/tables/fronts.csv",
            category="fronts",
            caption="../report/fronts.rst",
        ),
        md=f"{OUT}/tables/fronts.md",
    log:
        f"{OUT}/logs/fronts.log",
    conda:
        "../envs/granular-rt.yaml"
    shell:
        "grt fronts {input:q} -o {output.csv:q} > {log:q} 2>&1"
