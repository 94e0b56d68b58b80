world:
  ground: false
  obstacles:
    - {type: box, center: [10, 0], size: [2, 1, 25], yaw_deg: 30}
    - {type: cylinder, name: mast, center: [20, 5, 3], radius: 0.5, height: 12, yaw_deg: -90}
    - {type: sphere, center: [30, -4, 6], radius: 2.5}
