# Where every figure of docs/reproduction.md comes from: a workflow output of
#   snakemake --cores 2 --configfile config/paper.yaml
# (results/paper_periodic/ is its companion sweep), or of
#   snakemake --cores 2 --configfile config/hele_shaw.yaml
# (results/hele_shaw/). After a run,
#   python docs/img/reproduction/refresh.py
# copies them here, palette-reduced. tests/workflow/test_docs.py checks that this list, the
# figures docs/reproduction.md shows and the workflow's targets agree.
sizes_air.png: results/paper/figures/sizes_air.png
size_invariance_air.png: results/paper/figures/size_invariance_air.png
snapshots_liquid_18uPas.png: results/paper/figures/snapshots/fluid~liquid_viscosity~18_diameter~140_seed~0.png
stages_liquid_73uPas.png: results/paper/figures/stages/liquid_73uPas.png
stages_liquid_900uPas.png: results/paper/figures/stages/liquid_900uPas.png
stages_walled_early.png: results/paper/figures/stages/walled_early.png
stages_walled_late.png: results/paper/figures/stages/walled_late.png
stages_periodic.png: results/paper/figures/stages/periodic.png
periodic_master_air.png: results/paper_periodic/figures/master_air.png
periodic_master_air_fingering.png: results/paper_periodic/figures/master_air_fingering.png
periodic_sizes_air.png: results/paper_periodic/figures/sizes_air.png
periodic_size_invariance_air.png: results/paper_periodic/figures/size_invariance_air.png
hele_shaw_size_invariance_air.png: results/hele_shaw/figures/size_invariance_air.png
stages_hele_shaw.png: results/hele_shaw/figures/stages/hele_shaw.png
experiment_master_periodic.png: results/experiment/figures/master_study_periodic.png
experiment_size_invariance_air.png: results/experiment_sizes/figures/size_invariance_air.png
