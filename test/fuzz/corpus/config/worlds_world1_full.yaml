# The authors' later world_1: the four pillars of world1 plus pillars at (26, 9), (21, −9),
# (42, ±6) and a fountain at (7, 0). The fountain is Gazebo's stock model (not in the authors'
# repository); it is approximated here as a cylinder of 1.5 m radius, 2 m tall.
world:
  name: world1_full
  ground: true
  obstacles:
    - {type: box, name: pillar 17.5/0, center: [17.5, 0], size: [2, 1, 25]}
    - {type: box, name: pillar 26/6, center: [26, 6], size: [2, 1, 25]}
    - {type: box, name: pillar 26/-6, center: [26, -6], size: [2, 1, 25]}
    - {type: box, name: pillar 35.5/0, center: [35.5, 0], size: [2, 1, 25]}
    - {type: box, name: pillar 26/9, center: [26, 9], size: [2, 1, 25]}
    - {type: box, name: pillar 21/-9, center: [21, -9], size: [2, 1, 25]}
    - {type: box, name: pillar 42/6, center: [42, 6], size: [2, 1, 25]}
    - {type: box, name: pillar 42/-6, center: [42, -6], size: [2, 1, 25]}
    - {type: cylinder, name: fountain, center: [7, 0], radius: 1.5, height: 2}
