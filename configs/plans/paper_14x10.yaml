# The paper's simulation map (§4.1): a 14 x 10 grid, start (3, 4), goal (10, 5)
# in the paper's own coordinates (x = column to the east, y = row to the north,
# both 1-based; "coords: paper" reads every point that way).
#
# The paper's figures (Figs. 8-10) are NOT available to us: this obstacle layout
# is our own design, chosen so n = 0, 1, 2 give visibly different routes:
#   n = 0  classic A*: straight between the two animals, one cell from them;
#   n = 1  the gap between the animals closes: around one of them;
#   n = 2  the bottom passage closes too: over the top, round the northern animal.
# Black cells are static obstacles (never inflated); the two animals are
# single-cell obstacles that the paper's improved A* expands by n cells up,
# down, left and right (§3.5, Figs. 5-6: the cross footprint).
#
#   companion plan configs/plans/paper_14x10.yaml            # n from radius_m (2)
#   companion paper                                               # n = 0, 1, 2 figures + table
name: paper 14x10 (layout ours)
coords: paper
grid:
  rows: 10
  cols: 14
  cell_m: 1.0
start: [3, 4]
goal: [10, 5]
obstacles:
  - cell: [6, 10]            # closes the top edge above the northern animal
  - rect: [[2, 8], [3, 9]]
  - rect: [[12, 3], [12, 7]] # a wall east of the goal
  - rect: [[9, 1], [10, 2]]
animals:
  - {name: A1, at: [6, 3], radius_m: 2.0}
  - {name: A2, at: [6, 6], radius_m: 2.0}
inflation:
  footprint: cross           # the paper's expansion
  mode: paper                # diagonal 1.4, Manhattan heuristic (§3.3)
