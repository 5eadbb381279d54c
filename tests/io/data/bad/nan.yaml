format: cgplus-scene/1
objects:
  - id: box
    parent: scene
    geometry: [{type: box, size: [1, .nan, 1]}]
