# --set overrides travel as comments
#set mission.type=survey
#set mission.polygon=[[0, 0], [40, 0], [40, 30], [0, 30]]
#set mission.altitude=12
#set master.increment_m=2.5
#set mapper.inflation=round
#set world.obstacles=[{type: sphere, center: [5, 5, 5], radius: 2}]
