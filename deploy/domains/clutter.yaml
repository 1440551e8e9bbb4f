# The clutter domain: pick a target out of a cluttered table, re-arranging whatever is in
# the way (paper sec. 3.4, after the authors' r1t1 graph). Every augmented graph is this
# domain instantiated with the workspace of its moment: $target is the task's target and
# `blocker` the objects the motion layer found in the way of its grasp (blockers of
# blockers first, nearest the robot first). See docs/task_planning.md, "Task domains".
domain: clutter
entry: start
nodes:
  - start                                   # the workspace as sensed for this graph
  - target_grasped
  - blocker_removed
  - {name: target_picked, kind: success}    # the head
  - {name: deepen, kind: transition}        # a new augmented graph from the new workspace
hyperarcs:
  - name: grasp_target
    from: [start]
    to: target_grasped
    cost: 1
    actions: [pick $target]
  - name: deliver_target
    from: [target_grasped]
    to: target_picked
    cost: 1
    actions: [place $target, home]
  # One alternative per candidate; the cheapest untried one that the motion layer finds
  # feasible is carried out.
  - name: remove_blocker
    for_each: blocker
    from: [start]
    to: blocker_removed
    cost: 3
    rank_cost: 0.01
    actions: [pick $blocker, place $blocker]
  - name: next_graph
    from: [blocker_removed]
    to: deepen
    cost: 0
