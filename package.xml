<?xml version="1.0" encoding="UTF-8" standalone="no" ?>
<package format="1" xmlns="https://wiki.freecad.org/Package_Metadata">
  <name>Airbag Fold</name>
  <description>Fold flat airbags (two fabric panels sewn at the rim) through editable, parametric folds and write the FE mesh of the folded bag, with its reference geometry, for LS-DYNA, PAM-CRASH, Radioss and Abaqus.</description>
  <version>0.1.0</version>
  <date>2026-12-12</date>
  <maintainer email="dev@airbagfold.invalid">Airbag Fold developers</maintainer>
  <license file="LICENSE">LGPL-2.1-or-later</license>
  <url type="repository" branch="main">https://github.com/airbagfold/airbagfold</url>
  <url type="bugtracker">https://github.com/airbagfold/airbagfold/issues</url>
  <icon>resources/icons/AirbagFold.svg</icon>
  <freecadmin>0.20.0</freecadmin>
  <content>
    <workbench>
      <name>Airbag Fold</name>
      <classname>AirbagFoldWorkbench</classname>
      <subdirectory>./</subdirectory>
      <icon>resources/icons/AirbagFold.svg</icon>
      <freecadmin>0.20.0</freecadmin>
      <depend>fem</depend>
      <depend>sketcher</depend>
      <depend>part</depend>
      <tag>FEM</tag>
      <tag>airbag</tag>
      <tag>crash</tag>
    </workbench>
  </content>
  <depend type="python">numpy</depend>
  <depend type="python">scipy</depend>
  <depend type="python">nlopt</depend>
  <depend type="python">openmesh</depend>
  <depend type="python">meshio</depend>
</package>
