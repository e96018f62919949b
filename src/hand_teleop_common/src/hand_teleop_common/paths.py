"""Where a workspace package's files are (config/, launch/, msg/, ...) without a running ROS: the package
directory beside this one in a source checkout, else the one rospkg finds on ROS_PACKAGE_PATH."""

from pathlib import Path


def package_dir(name: str) -> Path:
    """Directory holding package `name`'s package.xml."""
    beside = Path(__file__).resolve().parents[3] / name
    if (beside / 'package.xml').is_file():
        return beside
    import rospkg  # only outside the source layout (an install space)

    return Path(rospkg.RosPack().get_path(name))
