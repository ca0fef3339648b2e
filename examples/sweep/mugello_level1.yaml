# Mass, power and lateral grip of the Supersport on Mugello at Level 1 (docs/sweep-spec.md).
# 27 cases on the centreline, with the ribbon built from the bundled KML edges.
name: mugello-mass-power-grip
circuits:
  - name: mugello
    edges: [../data/mugello/mugello_left_3d.kml, ../data/mugello/mugello_right_3d.kml]
    sectors: [1750, 3500]          # m along the spine from the line
vehicles:
  - file: ../vehicles/supersport.yaml
axes:
  - key: chassis.mass              # kg, bike + rider
    values: [245, 255, 265]
  - key: engine.torque_scale       # power: 0.95 = 5 % less torque at every rpm
    values: [0.95, 1.0, 1.05]
  - key: tyres.mu_y                # lateral friction
    values: [1.08, 1.13, 1.18]
levels: [1]
lines: [fixed]
