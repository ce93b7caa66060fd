$schema: "https://json-schema.org/draft/2020-12/schema"
description: the sweep of a granular-rt workflow (config/config.yaml)
type: object
additionalProperties: false
required: [base_config, output, seeds, air, liquids]
properties:
  base_config:
    type: string
    description: run configuration every point starts from (grt simulate's CONFIG.yaml)
  output:
    type: string
    description: folder of all results
  reduced_data:
    description: a folder of reduced fields (grt reduce) to analyse instead of simulating,
      DIR/NAME/RUN.nc with NAME the last part of output (data/paper for config/paper.yaml);
      null = simulate and reduce the runs
    oneOf:
      - {type: "null"}
      - {type: string}
  set:
    type: object
    description: section.key -> value overrides applied to every run
  seeds:
    type: integer
    minimum: 1
    maximum: 1000
    description: replicates per parameter point (seeds 0 .. seeds-1)
  air:
    type: object
    additionalProperties: false
    required: [diameters_um]
    properties:
      diameters_um:
        type: array
        items: {type: integer, exclusiveMinimum: 0, maximum: 100000}
        description: grain diameters [um] of the air runs (polystyrene); the ranges here are
          the package's (grt config), tested equal
      grain_density: {type: number, exclusiveMinimum: 0, maximum: 30000, default: 1050}
      set: {type: object, description: overrides for the air runs only}
      set_by_diameter:
        type: object
        description: overrides for one grain size (keys in um, as in diameters_um), e.g. a
          plate gap fixed in mm, plates.gap_d = 1 mm / d
        additionalProperties: {type: object}
      t_window:
        description: times [s] the scaling fit uses for this fluid's groups ([lo, hi];
          overrides analysis.t_window)
        type: array
        items: {type: number, minimum: 0}
        minItems: 2
        maxItems: 2
      subgroups:
        type: object
        description: NAME -> diameters [um], each a further group air_NAME of the scaling
          fit and the table (a subset of diameters_um)
        propertyNames: {pattern: "^[A-Za-z0-9]+$"}
        additionalProperties:
          type: array
          items: {type: integer}
          minItems: 1
  liquids:
    type: object
    additionalProperties: false
    required: [viscosities_mPa_s, diameter_um]
    properties:
      viscosities_mPa_s:
        type: array
        items: {type: number, exclusiveMinimum: 0, maximum: 1000000}
        description: liquid viscosities [mPa s]
      diameter_um: {type: integer, exclusiveMinimum: 0, maximum: 100000}
      grain_density: {type: number, exclusiveMinimum: 0, maximum: 30000, default: 2500}
      fluid_density: {type: number, exclusiveMinimum: 0, maximum: 30000, default: 1000}
      set: {type: object, description: overrides for the liquid runs only}
      t_window:
        description: times [s] the scaling fit uses for this fluid's groups ([lo, hi];
          overrides analysis.t_window)
        type: array
        items: {type: number, minimum: 0}
        minItems: 2
        maxItems: 2
      set_by_viscosity:
        type: object
        description: overrides for one viscosity (keys in mPa s, as in viscosities_mPa_s)
      t_window_by_viscosity:
        type: object
        description: the scaling fit's times [s] for one viscosity's group ([lo, hi]; keys
          in mPa s, as in viscosities_mPa_s; overrides t_window)
        additionalProperties:
          type: array
          items: {type: number, minimum: 0}
          minItems: 2
          maxItems: 2
  analysis:
    type: object
    additionalProperties: false
    properties:
      # band_d ... n_boot: granular_rt.analysis.options (python -m granular_rt.analysis.options
      # prints them; a test holds these to it)
      band_d:
        description: band height under the detachment front whose row means are the
          profile [d]
        type: number
        exclusiveMinimum: 0
        default: 10
      cell_d:
        description: "analysis cell, a multiple of the runs' output.analysis_cell (block
          means); null: the runs' own [d]"
        oneOf:
          - {type: "null"}
          - {type: number, exclusiveMinimum: 0}
      dependence:
        type: object
        additionalProperties: false
        description: the same runs analysed with another observable (band, cell), each
          group fitted in full with each and reported beside the nominal fit
          (tables/dependence.md, the master figure's last panel), not in its errors
        properties:
          band_d:
            type: array
            items: {type: number, exclusiveMinimum: 0}
            description: other band heights under the front [d]
          cell_d:
            type: array
            items: {type: number, exclusiveMinimum: 0}
            description: other analysis cells [d] (multiples of output.analysis_cell)
      threshold:
        description: "the front: where the row mean first falls below this fraction of the
          pack's solid fraction"
        type: number
        exclusiveMinimum: 0
        exclusiveMaximum: 1
        default: 0.5
      k_window:
        description: "zeta fit window in d k ([lo, hi]; null: automatic)"
        oneOf:
          - {type: "null"}
          - {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2, maxItems: 2}
      t_window:
        description: "times the scaling fit uses ([lo, hi]; null: all), inside each run's
          living front (from its band's filling to its front's end) [s]"
        oneOf:
          - {type: "null"}
          - {type: array, items: {type: number, minimum: 0}, minItems: 2, maxItems: 2}
      n_boot:
        description: bootstrap resamples of the replicates for the statistical errors (100
          give errors to ~7 %)
        type: integer
        minimum: 0
        maximum: 10000
        default: 100
      seed_scatter:
        type: array
        items: {type: string}
        description: groups whose seeds are also fitted one at a time
          (tables/seeds_GROUP.*, the scatter of single runs)
      window_scan:
        type: object
        additionalProperties: false
        required: [groups, k_windows]
        description: tables/windows_GROUP.*, the exponents of these groups for every
          combination of a zeta window (d k) and a time window [s]
        properties:
          groups: {type: array, items: {type: string}, minItems: 1}
          k_windows:
            type: array
            minItems: 1
            items: {type: array, items: {type: number, exclusiveMinimum: 0}, minItems: 2,
                    maxItems: 2}
          t_windows:
            type: array
            items: {type: array, items: {type: number, minimum: 0}, minItems: 2, maxItems: 2}
          by_group:
            type: object
            description: GROUP -> {k_windows, t_windows}, further groups of the scan with
              windows of their own (a key left out is the scan's)
            additionalProperties:
              type: object
              additionalProperties: false
              properties:
                k_windows:
                  type: array
                  minItems: 1
                  items: {type: array, items: {type: number, exclusiveMinimum: 0},
                          minItems: 2, maxItems: 2}
                t_windows:
                  type: array
                  items: {type: array, items: {type: number, minimum: 0}, minItems: 2,
                          maxItems: 2}
      reference:
        type: object
        additionalProperties: false
        required: [name]
        description: published exponents to test against every group (the collapse test
          and a verdict with the total errors) and to set beside ours in
          tables/exponents.md (a row of them, and each group's shift from them)
        properties:
          name: {type: string, pattern: "^[^:,]+$"}
          zeta: {type: number}
          z: {type: number}
          beta: {type: number}
      size_times:
        type: array
        items: {type: number, minimum: 0}
        minItems: 1
        description: times [s] of the rows of the figure of all grain sizes side by side
          (default half and all of the shortest run)
  stages:
    type: object
    description: NAME -> one run at chosen times, figures/stages/NAME.png
    propertyNames: {pattern: "^[A-Za-z0-9_]+$"}
    additionalProperties:
      type: object
      additionalProperties: false
      required: [run, times]
      properties:
        run:
          type: string
          description: a run of the sweep or of a study (its name under runs/)
        times:
          type: array
          items: {type: number, minimum: 0}
          minItems: 1
          description: times [s] of the panels
  companion:
    type: object
    additionalProperties: false
    required: [name, configfile]
    description: a second sweep made by the same command, from its own config file, its
      outputs in OUTPUT_NAME (its own output key is replaced)
    properties:
      name: {type: string, pattern: "^[A-Za-z0-9]+$"}
      configfile:
        type: string
        description: the companion sweep's config (relative to the working directory)
  resources:
    type: object
    additionalProperties: false
    description: the resources of the rules whose cost grows with the runs (every other
      rule's are the profiles' default-resources and set-resources)
    properties:
      simulate:
        type: object
        additionalProperties: false
        properties:
          threads: {type: integer, minimum: 1, description: numba threads of a run}
          mem_mb: {type: integer, minimum: 1}
          runtime: {type: integer, minimum: 1, description: "[min] a job's time limit"}
          resubmits:
            type: integer
            minimum: 0
            description: jobs a run may take after its first, each continuing from the
              checkpoint its time limit left (a run stopped by a guard fails at once)
      scaling:
        type: object
        additionalProperties: false
        description: the fits (rules scaling, windows and seeds)
        properties:
          mem_mb: {type: integer, minimum: 1}
          runtime: {type: integer, minimum: 1, description: "[min]"}
  studies:
    type: object
    additionalProperties: false
    required: [point, variants]
    description: variants of one point of the sweep, each a group in tables/sensitivity.*
      (null in a later config file leaves an earlier one's studies out)
    properties:
      point:
        type: object
        additionalProperties: false
        required: [fluid, diameter_um]
        properties:
          fluid: {enum: [air, liquid]}
          diameter_um: {type: integer, exclusiveMinimum: 0, maximum: 100000}
          viscosity_mPa_s: {type: number, exclusiveMinimum: 0, maximum: 1000000}
      set:
        type: object
        description: overrides of the study's base and every variant (the base then has runs
          of its own, study~base_...); without it the base is the point's own runs
      seeds:
        type: integer
        minimum: 1
        maximum: 1000
        default: 1
        description: runs per variant (an analysis-only variant re-analyses the base's runs)
      in_exponents:
        type: boolean
        default: false
        description: the variants' groups are rows of tables/exponents.* too, beside the
          sweep's groups and tested against analysis.reference (for variants that are
          systems of their own, not sensitivity checks)
      variants:
        type: object
        description: NAME (letters and digits) -> section.key -> value overrides; keys
          analysis.band_d, analysis.cell_d, analysis.threshold (profiles),
          analysis.k_window and analysis.t_window (the scaling fit) change the analysis only
        propertyNames: {pattern: "^[A-Za-z0-9]+$", not: {const: base}}
        additionalProperties:
          type: object
          minProperties: 1
          propertyNames:
            pattern: "^(analysis\\.(band_d|cell_d|threshold|k_window|t_window)|[a-z_]+\\.[a-z_0-9]+)$"
