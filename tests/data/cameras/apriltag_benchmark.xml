<?xml version="1.0"?>
<!-- The camera of ViSP's AprilTag benchmark images (Debian visp-images-data,
     AprilTag/benchmark/640x480): px = py = 700, u0 = 320, v0 = 240, no distortion. -->
<conf>
  <camera>
    <px>700</px>
    <py>700</py>
    <u0>320</u0>
    <v0>240</v0>
  </camera>
</conf>
