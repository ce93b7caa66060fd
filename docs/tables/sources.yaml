# Where every table of docs/reproduction.md and the README comes from: a workflow output of
#   snakemake --cores 2 --configfile config/paper_periodic.yaml --config reduced_data=data/paper
# (results/paper_periodic/), of
#   snakemake --cores 2 --configfile config/paper.yaml config/reanalysis/paper.yaml \
#     --config reduced_data=data/paper
# (results/reanalysis/paper/: the walled sweep without its studies), of
#   snakemake --cores 2 --configfile config/hele_shaw.yaml --config reduced_data=data/paper
# (results/hele_shaw/), or of config/experiment.yaml and config/experiment_sizes.yaml the same
# way (results/experiment/, results/experiment_sizes/); the
# default sweep's, of `snakemake --cores 2` (results/), and of the same with two threads a
# run, `snakemake --cores 2 --set-threads simulate=2 --config output=results/two_threads`.
# After a run, python docs/tables/refresh.py copies them here and fills the pages' table
# blocks; tests/workflow/test_docs.py checks that the blocks are these tables, that these
# are the workflow's outputs, and that every number the pages quote is in them.
periodic/exponents.md: results/paper_periodic/tables/exponents.md
periodic/exponents.csv: results/paper_periodic/tables/exponents.csv
periodic/dependence.md: results/paper_periodic/tables/dependence.md
periodic/dependence.csv: results/paper_periodic/tables/dependence.csv
periodic/fronts.md: results/paper_periodic/tables/fronts.md
periodic/windows_air_fingering.md: results/paper_periodic/tables/windows_air_fingering.md
periodic/windows_air_fingering.csv: results/paper_periodic/tables/windows_air_fingering.csv
periodic/windows_air_fingering_settling.md: results/paper_periodic/tables/windows_air_fingering_settling.md
periodic/seeds_air_fingering.md: results/paper_periodic/tables/seeds_air_fingering.md
periodic/seeds_air_fingering.csv: results/paper_periodic/tables/seeds_air_fingering.csv
periodic/sensitivity.md: results/paper_periodic/tables/sensitivity.md
walled/exponents.md: results/reanalysis/paper/tables/exponents.md
walled/exponents.csv: results/reanalysis/paper/tables/exponents.csv
walled/dependence.md: results/reanalysis/paper/tables/dependence.md
walled/dependence.csv: results/reanalysis/paper/tables/dependence.csv
walled/fronts.md: results/reanalysis/paper/tables/fronts.md
walled/windows_air_fingering.md: results/reanalysis/paper/tables/windows_air_fingering.md
walled/windows_air_fingering.csv: results/reanalysis/paper/tables/windows_air_fingering.csv
hele_shaw/exponents.md: results/hele_shaw/tables/exponents.md
hele_shaw/exponents.csv: results/hele_shaw/tables/exponents.csv
hele_shaw/dependence.md: results/hele_shaw/tables/dependence.md
hele_shaw/dependence.csv: results/hele_shaw/tables/dependence.csv
hele_shaw/fronts.md: results/hele_shaw/tables/fronts.md
hele_shaw/windows_air.md: results/hele_shaw/tables/windows_air.md
hele_shaw/windows_air.csv: results/hele_shaw/tables/windows_air.csv
hele_shaw/windows_air_settling.md: results/hele_shaw/tables/windows_air_settling.md
hele_shaw/sensitivity.md: results/hele_shaw/tables/sensitivity.md
experiment/exponents.md: results/experiment/tables/exponents.md
experiment/exponents.csv: results/experiment/tables/exponents.csv
experiment/fronts.md: results/experiment/tables/fronts.md
experiment/dependence.md: results/experiment/tables/dependence.md
experiment/dependence.csv: results/experiment/tables/dependence.csv
experiment/windows_study_periodic.md: results/experiment/tables/windows_study_periodic.md
experiment/windows_study_periodic.csv: results/experiment/tables/windows_study_periodic.csv
experiment/windows_study_periodic_settling.md: results/experiment/tables/windows_study_periodic_settling.md
experiment/windows_air.md: results/experiment/tables/windows_air.md
experiment/windows_air.csv: results/experiment/tables/windows_air.csv
experiment/windows_air_settling.md: results/experiment/tables/windows_air_settling.md
experiment/seeds_study_periodic.md: results/experiment/tables/seeds_study_periodic.md
experiment/seeds_study_periodic.csv: results/experiment/tables/seeds_study_periodic.csv
experiment/seeds_air.md: results/experiment/tables/seeds_air.md
experiment/seeds_air.csv: results/experiment/tables/seeds_air.csv
experiment_sizes/exponents.md: results/experiment_sizes/tables/exponents.md
experiment_sizes/exponents.csv: results/experiment_sizes/tables/exponents.csv
default/exponents.md: results/tables/exponents.md
default/exponents.csv: results/tables/exponents.csv
default_two_threads/exponents.md: results/two_threads/tables/exponents.md
default_two_threads/exponents.csv: results/two_threads/tables/exponents.csv
