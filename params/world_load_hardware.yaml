# The world of params/world_load.yaml under the hardware profile of the paper's team (params/hardware_paper_team.yaml:
# each model and its source there), for `launch_scripts/scenario.sh --profile hardware`.
extends: [world_load.yaml, hardware_paper_team.yaml]
