rig: bad
arms: {gold: {}}
