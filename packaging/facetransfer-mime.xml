<?xml version="1.0" encoding="UTF-8"?>
<!-- FaceTransfer project files (facetransfer-project/1 JSON), so file
     managers open them in the app. -->
<mime-info xmlns="http://www.freedesktop.org/standards/shared-mime-info">
  <mime-type type="application/x-facetransfer-project">
    <comment>FaceTransfer project</comment>
    <sub-class-of type="application/json"/>
    <generic-icon name="application-x-generic"/>
    <glob pattern="*.ftproj"/>
  </mime-type>
</mime-info>
