# Aortic dissection as fluid-structure-crack interaction: the workflow.
#
#   snakemake --cores all                 the default case (config/config.yaml)
#   snakemake --cores all results/<case>/mesh.msh         one case's mesh
#   snakemake --cores all results/<case>/timeseries.nc    ... solved and post-processed
#   snakemake --cores all results/<case>/figures/timeseries.png
#
# Scientific settings live in config/, their schema in workflow/schemas/, the rules in
# workflow/rules/, cluster settings only in profiles/.


configfile: "config/config.yaml"


include: "workflow/rules/common.smk"
include: "workflow/rules/mesh.smk"
include: "workflow/rules/solve.smk"
include: "workflow/rules/postprocess.smk"


rule all:
    default_target: True
    input:
        case_outputs(config["default_case"]),
