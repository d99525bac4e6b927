# Terrain class table of the example site: its label images are class-id PNGs with the
# synthetic segmenter's ids 0 void, 1 asphalt, 2 grass, 3 gravel. Paved and gravel surfaces are
# both `road` for latnav's features (see perception/LabelImage.hpp for the format).
classes:
  - name: road
    labels: [1, 3]
  - name: grass
    labels: [2]
ignore: [0]
