<?xml version="1.0" encoding="UTF-8"?>
<component type="desktop-application">
  <id>io.github.trackstation.TrackStation</id>
  <metadata_license>CC0-1.0</metadata_license>
  <name>TrackStation</name>
  <summary>Trajectory tracking ground station for differential-drive robots</summary>
  <description>
    <p>
      TrackStation is a supervisory ground station for differential-drive mobile robots, together with the
      feedforward kinematic tracking controller the robot runs, with the paper's fixed and scheduled gains.
    </p>
    <p>Features:</p>
    <ul>
      <li>Design reference trajectories and check them against the robot's wheel limits</li>
      <li>Run them on the simulated robot or on a real one behind a serial bridge: upload, start, stop and an emergency stop</li>
      <li>Live plots of the path, the velocities and the tracking errors, and the link health of bridge and robot</li>
      <li>Every run recorded to a log that replays in the same plots or turns into a report</li>
    </ul>
  </description>
  <launchable type="desktop-id">io.github.trackstation.TrackStation.desktop</launchable>
  <developer_name>The TrackStation maintainers</developer_name>
  <categories>
    <category>Science</category>
    <category>Robotics</category>
  </categories>
  <keywords>
    <keyword>robot</keyword>
    <keyword>trajectory</keyword>
    <keyword>tracking</keyword>
    <keyword>ground station</keyword>
  </keywords>
  <provides>
    <binary>trackstation</binary>
    <binary>trackstation-robot-sim</binary>
  </provides>
  <content_rating type="oars-1.1"/>
</component>
