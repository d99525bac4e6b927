# Terrain class table for label images in RUGD's colour coding (RUGD_annotation-colormap.txt, as
# in ../shared/data/segmentation/rugd): which segmenter labels vote for which of latnav's terrain
# features (perception/LabelImage.hpp has the format).
#   latnav features build ... --keyframes K --camera C --classes features/rugd_terrain.yaml \
#     --colours RUGD_annotation-colormap.txt
# Paved, loose and bare surfaces are all `road` (paper §3.2). Objects (poles, vehicles, people,
# fences, ...) vote for nothing: the LiDAR gives the obstacle map, and the ground under an object
# takes its label from the views that see it. Every RUGD label is listed (unlisted: error).
classes:
  - name: road
    labels: [asphalt, concrete, gravel, dirt, sand, mulch, rock-bed]
  - name: grass
    labels: [grass]
  - name: tree
    labels: [tree, bush, log]
  - name: building
    labels: [building]
  - name: water
    labels: [water]
ignore: [void, sky, pole, vehicle, container/generic-object, bicycle, person, fence, sign, rock, bridge, picnic-table]
unlisted: error
