method: contact_explore
budget: 100
explore:
  sigmas: [0.1]
protocol:
  shakes:
    - {name: translation, mount_joint: 2, amplitude: 0.2}
