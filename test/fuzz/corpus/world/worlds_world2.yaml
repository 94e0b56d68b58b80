# World 2 of the paper: the U-Wall_2 model at x = 34, opening toward the start, 25 m tall.
# Back wall x 34.0–34.2, y −21.0…20.8; arms 0.2 m thick (y 20.8…21.0 and −21.2…−21.0) from
# x 22.0 to 39.2, thickened to 1 m more (y 21…22 and −22.2…−21.2) for x 22…27.
world:
  name: world2
  ground: true
  obstacles:
    - {type: box, name: U-wall back, center: [34.1, -0.1], size: [0.2, 41.8, 25]}
    - {type: box, name: U-wall arm +y, center: [30.6, 20.9], size: [17.2, 0.2, 25]}
    - {type: box, name: U-wall arm -y, center: [30.6, -21.1], size: [17.2, 0.2, 25]}
    - {type: box, name: U-wall arm +y thick, center: [24.5, 21.5], size: [5, 1, 25]}
    - {type: box, name: U-wall arm -y thick, center: [24.5, -21.7], size: [5, 1, 25]}
