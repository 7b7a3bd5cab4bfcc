// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// tstdepth_eval: evaluates a TST model (or predictions saved earlier) over a dataset with the
// paper's protocol (doc/evaluation.md) and prints the paper's table row.
//   tstdepth_eval --model=models/tst.onnx --list=nyu/test_list.txt --dataset=nyu --json=nyu.json
//   tstdepth_eval --predictions=preds/ --list=kitti/eigen_test.txt --dataset=kitti_eigen
//   tstdepth_eval --model=models/tst.onnx --nyu-mat=nyu_depth_v2_labeled.mat --split=test_ndxs.txt
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/core/utils/filesystem.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/tstdepth.hpp>
#include "json_writer.hpp"
#include "sample_utils.hpp"

#include <cstdio>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>

namespace td = cv::tstdepth;

static const char* const kKeys =
    "{help h usage ?   |        | print this help }"
    "{model m          |        | exported TST ONNX model (cv::dnn form); or use --predictions }"
    "{predictions p    |        | folder of existing predictions, one per frame: <name>.npy (float32 m), "
    "<name>.tiff/.exr/.pfm (float32 m) or <name>.png (16-bit mm); <name> = the image path relative to "
    "the list's folder without extension (nyu_00001 for --nyu-mat) }"
    "{list l           |        | list file of 'image_path depth_path' lines, relative to its folder }"
    "{nyu-mat          |        | NYU Depth V2 nyu_depth_v2_labeled.mat instead of --list (needs OpenCV hdf) "
    "}"
    "{split            |        | with --nyu-mat: text file of 1-based frame indices (e.g. the 654 Eigen "
    "test ones) }"
    "{dataset d        | none   | protocol: nyu, kitti_garg, kitti_eigen or none }"
    "{depth-encoding e | auto   | ground-truth encoding: auto, mm, kitti, tum, sun, tenth_mm, nyu_raw, "
    "metres, "
    "velodyne; auto = 16-bit mm, float m, .bin Velodyne (kitti for the kitti datasets) }"
    "{size s           |        | network input HxW (e.g. 480x640); default: the model's own }"
    "{camera           |        | with --model: the frames' camera intrinsics file (OpenCV YAML/XML/JSON "
    "with camera_matrix, as calibrateCamera's sample writes), for frames of another lens than the "
    "model's training camera }"
    "{fx               | 0      | with --model: the frames' focal length x in pixels (0: the model's "
    "training camera) }"
    "{fy               | 0      | the frames' focal length y in pixels (0: = fx) }"
    "{median-scaling   | false  | scale each prediction by median(gt)/median(pred) first }"
    "{flip             | false  | average the prediction with that of the mirrored image }"
    "{json             |        | write the dataset's metrics as JSON to this path }"
    "{csv              |        | write per-image metrics as CSV to this path }"
    "{save-predictions |        | with --model: write each prediction as <DIR>/<name>.npy (reusable with "
    "--predictions) }"
    "{resume           | false  | with --save-predictions: reuse the predictions an interrupted run of the "
    "same options saved there }"
    "{save-ground-truth |       | write each decoded ground truth as <DIR>/<name>.npy (float32 m, 0 = "
    "invalid; for figures) }"
    "{progress         | true   | show a progress bar on stderr }"
    "{precision        | fp32   | with --model: fp32, bf16 (the GEMMs in bfloat16, AVX512-BF16 CPUs) or int8 "
    "(AVX512-VNNI CPUs) }";

static td::EvalProtocol parseProtocol(const std::string& s)
{
    static const std::map<std::string, td::EvalProtocol> m = {{"none", td::EVAL_NONE},
                                                              {"nyu", td::EVAL_NYU},
                                                              {"kitti_garg", td::EVAL_KITTI_GARG},
                                                              {"kitti_eigen", td::EVAL_KITTI_EIGEN}};
    auto it = m.find(s);
    if (it == m.end())
        CV_Error(cv::Error::StsBadArg,
                 "--dataset: expected nyu, kitti_garg, kitti_eigen or none, got '" + s + "'");
    return it->second;
}

static int parseEncoding(const std::string& s, td::EvalProtocol protocol)
{
    static const std::map<std::string, int> m = {{"mm", td::DEPTH_MILLIMETRES},
                                                 {"kitti", td::DEPTH_KITTI_PNG},
                                                 {"tum", td::DEPTH_TUM},
                                                 {"sun", td::DEPTH_SUN_RGBD},
                                                 {"tenth_mm", td::DEPTH_TENTH_MILLIMETRES},
                                                 {"nyu_raw", td::DEPTH_NYU_RAW_DISPARITY},
                                                 {"metres", td::DEPTH_METRES},
                                                 {"velodyne", td::DEPTH_KITTI_VELODYNE}};
    if (s == "auto")
        // KITTI's official depth PNGs are /256, not millimetres; .bin scans are still detected.
        return (protocol == td::EVAL_KITTI_GARG || protocol == td::EVAL_KITTI_EIGEN) ? -1 : td::DEPTH_AUTO;
    auto it = m.find(s);
    if (it == m.end())
        CV_Error(cv::Error::StsBadArg, "--depth-encoding: unknown encoding '" + s + "'");
    return it->second;
}

static cv::Mat readPrediction(const std::string& dir, const std::string& name)
{
    // A prediction is metres whatever its container, except 16-bit PNG, which is millimetres.
    const char* exts[] = {".npy", ".tiff", ".tif", ".exr", ".pfm", ".png"};
    for (const char* ext : exts)
    {
        const std::string path = dir + "/" + name + ext;
        if (!std::ifstream(path).good())
            continue;
        return td::readDepth(path, std::string(ext) == ".png" ? td::DEPTH_MILLIMETRES : td::DEPTH_METRES);
    }
    CV_Error(cv::Error::StsObjectNotFound, "No prediction for frame '" + name + "' in '" + dir +
                                               "' (looked for " + name + ".npy/.tiff/.tif/.exr/.pfm/.png)");
}

// DIR/<name>.npy, creating the sub-folders a frame name carries (names keep the list's layout).
// Written to a temporary name and renamed, so a run killed mid-write never leaves a partial file
// that --resume would take for a prediction.
static void saveFrameNpy(const std::string& dir, const std::string& name, const cv::Mat& m)
{
    const std::string out = dir + "/" + name + ".npy", part = out + ".part";
    cv::utils::fs::createDirectories(cv::utils::fs::getParent(out));
    td::saveNpy(part, m);
    if (std::rename(part.c_str(), out.c_str()) != 0)
        CV_Error(cv::Error::StsError, "cannot rename '" + part + "' to '" + out + "'");
}

// --resume: the prediction an earlier run saved for this frame, if it is there and whole.
static bool readSavedPrediction(const std::string& dir, const std::string& name, cv::Size imageSize,
                                cv::Mat& pred)
{
    const std::string path = dir + "/" + name + ".npy";
    if (!std::ifstream(path).good())
        return false;
    try
    {
        pred = td::readDepth(path, td::DEPTH_METRES);
    }
    catch (const cv::Exception&)
    {
        return false;  // unreadable: estimated again and overwritten
    }
    return pred.size() == imageSize;
}

// What makes two runs' predictions the same; --resume refuses a folder saved with other options.
static void checkResumeStamp(const std::string& dir, const std::string& stamp, bool resume)
{
    const std::string path = dir + "/tstdepth_eval_options.txt";
    std::ifstream in(path);
    std::string saved((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (resume && in.is_open() && saved != stamp)
        CV_Error(cv::Error::StsBadArg, "--resume: '" + dir + "' holds predictions of other options:\n" +
                                           saved + "this run:\n" + stamp +
                                           "use another --save-predictions folder, or the same options");
    cv::utils::fs::createDirectories(dir);
    std::ofstream out(path);
    out << stamp;
    if (!out)
        CV_Error(cv::Error::StsError, "--save-predictions: cannot write '" + path + "'");
}

static void printProgress(int done, int total, double secondsPerImage)
{
    const int width = 30, filled = total ? (int)((long long)width * done / total) : width;
    std::fprintf(stderr, "\r[%s%s] %d/%d  %.1f ms/image", std::string(filled, '#').c_str(),
                 std::string(width - filled, '.').c_str(), done, total, secondsPerImage * 1e3);
    if (done == total)
        std::fprintf(stderr, "\n");
    std::fflush(stderr);
}

static std::string csvField(const std::string& s)
{
    if (s.find_first_of(",\"\n") == std::string::npos)
        return s;
    std::string q = "\"";
    for (char c : s)
        q += c == '"' ? std::string("\"\"") : std::string(1, c);
    return q + "\"";
}

static void writeJson(const std::string& path, const td::DepthMetrics& m, int images, int skipped,
                      const std::string& protocol, bool medianScaling)
{
    using J = tstdepth_samples::JsonWriter;
    J json;
    json.beginObject()
        .value("delta1", J::significant(m.delta1))
        .value("delta2", J::significant(m.delta2))
        .value("delta3", J::significant(m.delta3))
        .value("absRel", J::significant(m.absRel))
        .value("sqRel", J::significant(m.sqRel))
        .value("rmse", J::significant(m.rmse))
        .value("rmseLog", J::significant(m.rmseLog))
        .value("log10", J::significant(m.log10))
        .value("silog", J::significant(m.silog))
        .value("images", images)
        .value("skipped", skipped)
        .value("validPixels", (long long)m.validPixels)
        .value("meanScale", J::significant(m.scale))
        .value("protocol", protocol)
        .value("medianScaling", medianScaling)
        .end();
    std::ofstream f(path, std::ios::binary);
    if (!f)
        CV_Error(cv::Error::StsError, "--json: cannot write '" + path + "'");
    f << json.str();
    if (!f)
        CV_Error(cv::Error::StsError, "--json: writing '" + path + "' failed");
}

int main(int argc, char** argv)
{
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);  // a warning per custom node
    cv::CommandLineParser parser(argc, argv, kKeys);
    parser.about("Evaluates TST depth over a dataset with the paper's protocol (BTS / GLPDepth metrics, "
                 "per-image averages; see doc/evaluation.md) and prints d1 d2 d3 AbsRel SqRel RMSE.");
    if (parser.has("help"))
    {
        parser.printMessage();
        return 0;
    }
    if (tstdepth_samples::reportSpaceSeparatedValue(argc, argv, "tstdepth_eval"))
        return 2;
    const std::string modelPath = parser.get<std::string>("model");
    const std::string predDir = parser.get<std::string>("predictions");
    const std::string listPath = parser.get<std::string>("list");
    const std::string nyuMat = parser.get<std::string>("nyu-mat");
    const std::string splitPath = parser.get<std::string>("split");
    const std::string datasetName = parser.get<std::string>("dataset");
    const std::string encodingName = parser.get<std::string>("depth-encoding");
    const std::string sizeText = parser.get<std::string>("size");
    const std::string cameraPath = parser.get<std::string>("camera");
    const double fxArg = parser.get<double>("fx"), fyArg = parser.get<double>("fy");
    const std::string precisionText = parser.get<std::string>("precision");
    const bool medianScaling = parser.get<bool>("median-scaling");
    const bool flip = parser.get<bool>("flip");
    const std::string jsonPath = parser.get<std::string>("json");
    const std::string csvPath = parser.get<std::string>("csv");
    const std::string saveDir = parser.get<std::string>("save-predictions");
    const std::string saveGtDir = parser.get<std::string>("save-ground-truth");
    const bool progress = parser.get<bool>("progress");
    const bool resume = parser.get<bool>("resume");
    if (!parser.check())
    {
        parser.printErrors();
        return 2;
    }
    if (modelPath.empty() == predDir.empty())
    {
        std::cerr << "tstdepth_eval: give exactly one of --model (run a model) and --predictions (read "
                     "saved predictions); see --help\n";
        return 2;
    }
    if (listPath.empty() == nyuMat.empty())
    {
        std::cerr << "tstdepth_eval: give exactly one of --list and --nyu-mat; see --help\n";
        return 2;
    }
    if (resume && saveDir.empty())
    {
        std::cerr
            << "tstdepth_eval: --resume needs --save-predictions (the folder an interrupted run saved to)\n";
        return 2;
    }
    if (!predDir.empty() &&
        (flip || !saveDir.empty() || !sizeText.empty() || !cameraPath.empty() || fxArg != 0 || fyArg != 0))
    {
        std::cerr
            << "tstdepth_eval: --flip, --size, --camera, --fx, --fy and --save-predictions need --model\n";
        return 2;
    }
    try
    {
        const td::EvalProtocol protocol = parseProtocol(datasetName);
        int encoding = parseEncoding(encodingName, protocol);
        cv::Ptr<td::DepthDataset> dataset;
        if (!listPath.empty())
        {
            if (encoding == -1)  // auto under a KITTI protocol: PNG /256, .bin still detected
                encoding = td::DEPTH_KITTI_PNG;
            dataset = td::DepthDataset::createFromList(listPath, encoding);
        }
        else
            dataset = td::DepthDataset::createNyuLabeled(nyuMat, splitPath);

        cv::Ptr<td::DepthEstimator> estimator;
        tstdepth_samples::CameraOption camera;
        if (!modelPath.empty())
        {
            td::DepthEstimator::Params params;
            camera = tstdepth_samples::readCameraOption(cameraPath, fxArg, fyArg);
            params.fx = camera.fx;
            params.fy = camera.fy;
            if (!sizeText.empty())
                params.inputSize = tstdepth_samples::parseSizeHxW(sizeText);
            params.precision = tstdepth_samples::parsePrecision(precisionText);
            params.flipAverage = flip;
            estimator = td::DepthEstimator::create(modelPath, params);
            if (!saveDir.empty())
                checkResumeStamp(saveDir,
                                 cv::format("model: %s\nsize: %s\nprecision: %s\nflip: %d\nfx: %.17g\n"
                                            "fy: %.17g\n",
                                            modelPath.c_str(), sizeText.c_str(), precisionText.c_str(),
                                            (int)flip, camera.fx, camera.fy),
                                 resume);
        }

        std::ofstream csv;
        if (!csvPath.empty())
        {
            csv.open(csvPath);
            if (!csv)
                CV_Error(cv::Error::StsError, "--csv: cannot write '" + csvPath + "'");
            csv << "index,name,valid_pixels,scale,delta1,delta2,delta3,absRel,sqRel,rmse,rmseLog,log10,"
                   "silog\n";
        }

        td::DepthMetricsAccumulator acc(protocol, medianScaling);
        const int n = dataset->size();
        cv::TickMeter total;
        total.start();
        for (int i = 0; i < n; i++)
        {
            // A one-line error naming the frame is worth more than a bare exception after an hour.
            td::DepthSample s;
            cv::Mat pred;
            td::DepthMetrics m;
            try
            {
                s = dataset->load(i);
                if (estimator && resume && readSavedPrediction(saveDir, s.name, s.image.size(), pred))
                    ;  // saved by the interrupted run
                else if (estimator)
                {
                    camera.checkImageSize(s.image.size(), "the image");
                    estimator->estimate(s.image, pred);
                    if (!saveDir.empty())
                        saveFrameNpy(saveDir, s.name, pred);
                }
                else
                    pred = readPrediction(predDir, s.name);
                if (!saveGtDir.empty())
                    saveFrameNpy(saveGtDir, s.name, s.depth);
                m = acc.evaluate(pred, s.depth);
            }
            catch (const cv::Exception& e)
            {
                CV_Error(e.code, cv::format("frame %d ('%s'): ", i, dataset->name(i).c_str()) + e.err);
            }
            if (csv.is_open())
                csv << cv::format("%d,%s,%lld,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g\n", i,
                                  csvField(s.name).c_str(), (long long)m.validPixels, m.scale, m.delta1,
                                  m.delta2, m.delta3, m.absRel, m.sqRel, m.rmse, m.rmseLog, m.log10, m.silog);
            if (progress)
            {
                total.stop();
                printProgress(i + 1, n, total.getTimeSec() / (i + 1));
                total.start();
            }
        }
        total.stop();

        const td::DepthMetrics m = acc.mean();
        std::cout << "images: " << n;
        if (dataset->skipped())
            std::cout << " (" << dataset->skipped() << " list entries without ground truth skipped)";
        std::cout << "\nprotocol: " << datasetName << (medianScaling ? ", median scaling" : "")
                  << (flip ? ", flip averaging" : "")
                  << (camera.fx > 0 ? cv::format(", camera fx %g fy %g px", camera.fx,
                                                 camera.fy > 0 ? camera.fy : camera.fx)
                                    : std::string())
                  << "\n";
        if (medianScaling)
            std::cout << cv::format("mean scale: %.4f\n", m.scale);
        std::cout << "    d1      d2      d3  AbsRel   SqRel    RMSE | RMSElog   log10   SILog\n";
        std::cout << cv::format(" %.3f   %.3f   %.3f   %.3f   %.3f   %.3f |   %.3f   %.3f  %6.3f\n", m.delta1,
                                m.delta2, m.delta3, m.absRel, m.sqRel, m.rmse, m.rmseLog, m.log10, m.silog);
        if (!jsonPath.empty())
            writeJson(jsonPath, m, n, dataset->skipped(), datasetName, medianScaling);
        if (csv.is_open() && !csv.flush())
            CV_Error(cv::Error::StsError, "--csv: writing '" + csvPath + "' failed");
    }
    catch (const cv::Exception& e)
    {
        std::cerr << "\ntstdepth_eval: error: " << e.err << "\n";
        return 1;
    }
    return 0;
}
