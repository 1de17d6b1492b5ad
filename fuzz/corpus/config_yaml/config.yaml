preset: kitti-2022
default:
  max_age: 3
classes:
  Car: {metric: giou_3d, threshold: -0.2, algorithm: hungarian, min_hits: 3, max_age: 2}
  Pedestrian:
    metric: dist_3d
    threshold: 1.0
    noise: {measurement_variance: 0.5, process_velocity_variance: 0.02}
