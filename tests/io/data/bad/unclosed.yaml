format: cgplus-scene/1
objects:
  - id: box
    geometry: [{type: box, size: [1, 1, 1]}
