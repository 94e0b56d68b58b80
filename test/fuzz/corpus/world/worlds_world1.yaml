# World 1 of the paper: four pillars ("pencil" model: 2 m along x, 1 m along y, 25 m tall).
# (17.5, 0) and (35.5, 0) block the direct line start (0, 0) → goal (50, 0) one after the other;
# (26, ±6) narrow the way between them, so after 3 m inflation only narrow passages remain.
world:
  name: world1
  ground: true
  obstacles:
    - {type: box, name: pillar 17.5/0, center: [17.5, 0], size: [2, 1, 25]}
    - {type: box, name: pillar 26/6, center: [26, 6], size: [2, 1, 25]}
    - {type: box, name: pillar 26/-6, center: [26, -6], size: [2, 1, 25]}
    - {type: box, name: pillar 35.5/0, center: [35.5, 0], size: [2, 1, 25]}
