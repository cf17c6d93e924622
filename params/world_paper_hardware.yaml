# The paper's world as IMPERFECT as its hardware (issue 15's hardware profile), read by sim_bridge_node
# (parameter world_file): the ideal world params/world_paper.yaml under the hardware profile's models,
# params/hardware_paper_team.yaml (each with its source there). coop_world::world_file merges them.
extends: [world_paper.yaml, hardware_paper_team.yaml]
